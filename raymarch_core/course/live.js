// The workbook's live canvases: each lesson scene, rendered in the page by WebGL2.
//
// Each <figure class="live" data-scene="NAME"> has its scene in a <script type="application/json">
// written by course/workbook.py: the live shader (engines/glsl/live.py), the options, the
// scene's setting and its uniforms as the gl engine computes them.  The page writes the
// setting's #defines where the shader marks them (the same lines as live.defines), renders
// into two float targets exactly as the gl engine does, and shows the colour through an sRGB
// pass.  No server and no build step: it works from file:// and from any static host.
//
// For the tests: window.raymarch.read(name) renders the scene at its own view and returns
// its float pixels; window.raymarch.source(name) is the last source it compiled;
// window.raymarch.errors lists what went wrong (a compile log, a missing WebGL2).
"use strict";

(function () {
  const DISPLAY_FRAGMENT = `#version 300 es
precision highp float;
uniform sampler2D image;  // linear RGB, as the gl engine renders it
out vec4 colour;
vec3 srgb(vec3 c) {       // image.srgb_encode
    c = clamp(c, 0.0, 1.0);
    return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(0.0031308, c));
}
void main() {  // the canvas is the target's size: one texel a pixel, rows from the bottom in both
    colour = vec4(srgb(texelFetch(image, ivec2(gl_FragCoord.xy), 0).rgb), 1.0);
}
`;
  const errors = [];
  const scenes = {};

  // --- the camera: camera.make_view and preview.Orbit, in float64 as in Python -------------
  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
  const scale = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const length = (a) => Math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  const unit = (a) => scale(a, 1 / length(a));

  function makeView(position, target, up) {  // camera.make_view
    const forward = unit(sub(target, position));
    if (length(cross(forward, unit(up))) <= 1e-9) {  // camera.fallback_up
      up = length(cross(forward, [0, 1, 0])) > 1e-9 ? [0, 1, 0] : [0, 0, -1];
    }
    const right = unit(cross(forward, up));
    return {forward: forward, right: right, up: cross(right, forward)};
  }

  class Orbit {  // preview.Orbit: yaw and pitch around the target, at a distance
    constructor(position, target) {
      const offset = sub(position, target);
      this.target = target;
      this.distance = length(offset);
      this.yaw = Math.atan2(offset[0], offset[2]);
      this.pitch = Math.asin(Math.max(-1, Math.min(1, offset[1] / this.distance)));
    }
    drag(dx, dy) {
      this.yaw -= 0.01 * dx;
      this.pitch = Math.max(-1.5, Math.min(1.5, this.pitch + 0.01 * dy));
    }
    zoom(steps) { this.distance *= Math.pow(0.9, steps); }
    get position() {
      const c = Math.cos(this.pitch);
      const d = [c * Math.sin(this.yaw), Math.sin(this.pitch), c * Math.cos(this.yaw)];
      return add(this.target, scale(d, this.distance));
    }
  }

  // --- the settings' #defines: live.defines ---------------------------------------------
  function defines(options, s) {
    const mirrors = options.mirrors && s.shading === "lit" && s.max_bounces > 0;
    let text = `#define MAX_STEPS ${s.max_steps}\n`;
    if (mirrors) text += `#define MAX_BOUNCES ${s.max_bounces}\n`;
    text += `#define SHADING_${s.shading.toUpperCase()}\n`;
    if (options.shadows.length > 1) text += `#define SHADOWS_${s.shadows.toUpperCase()}\n`;
    if (s.relaxed) text += "#define RELAXED\n";
    if (mirrors) text += "#define MIRRORS\n";
    return text;
  }

  // --- one live scene ---------------------------------------------------------------------
  class Live {
    constructor(figure, data) {
      this.figure = figure;
      this.data = data;
      this.name = data.name;
      this.width = data.width;
      this.height = data.height;
      this.setting = Object.assign({}, data.setting);
      this.knobs = Object.assign({}, data.knobs);
      this.aa = true;  // render.samples: the scene's own anti-aliasing, switched by its button
      this.dragging = false;
      this.reset();
      this.canvas = figure.querySelector("canvas");
      this.status = figure.querySelector(".status");
      const gl = this.canvas.getContext("webgl2", {preserveDrawingBuffer: true, antialias: false});
      if (!gl) return this.fail("this browser has no WebGL2: the still pictures below are the gl engine's");
      if (!gl.getExtension("EXT_color_buffer_float")) {
        return this.fail("this browser's WebGL2 cannot render to float targets (EXT_color_buffer_float): the still "
                         + "pictures below are the gl engine's");
      }
      this.gl = gl;
      this.programs = {};
      this.targets();
      this.display = this.link(data.vertex, DISPLAY_FRAGMENT, "the display pass");
      this.controls();
      this.draw();
    }

    fail(message) {
      errors.push(`${this.name}: ${message}`);
      this.figure.classList.add("no-webgl");
      this.status.textContent = message;
      return undefined;
    }

    reset() {  // the scene's own view: the uniforms as the gl engine computes them
      this.uniforms = Object.assign({}, this.data.uniforms);
      this.orbit = new Orbit(this.data.camera.position, this.data.camera.target);
    }

    targets() {  // colour (linear RGB, A = hit) and aux (Z, steps), as engines/gl.render_gl
      const gl = this.gl;
      this.textures = [0, 1].map(() => {
        const t = gl.createTexture();
        gl.bindTexture(gl.TEXTURE_2D, t);
        gl.texStorage2D(gl.TEXTURE_2D, 1, gl.RGBA32F, this.width, this.height);
        gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
        gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
        return t;
      });
      this.fbo = gl.createFramebuffer();
      gl.bindFramebuffer(gl.FRAMEBUFFER, this.fbo);
      this.textures.forEach((t, k) => gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0 + k,
                                                              gl.TEXTURE_2D, t, 0));
      gl.drawBuffers([gl.COLOR_ATTACHMENT0, gl.COLOR_ATTACHMENT1]);
      gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    }

    link(vertex, fragment, what) {
      const gl = this.gl;
      const compile = (kind, text) => {
        const shader = gl.createShader(kind);
        gl.shaderSource(shader, text);
        gl.compileShader(shader);
        if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS)) {
          throw new Error(`${what} does not compile:\n${gl.getShaderInfoLog(shader)}`);
        }
        return shader;
      };
      const program = gl.createProgram();
      gl.attachShader(program, compile(gl.VERTEX_SHADER, vertex));
      gl.attachShader(program, compile(gl.FRAGMENT_SHADER, fragment));
      gl.linkProgram(program);
      if (!gl.getProgramParameter(program, gl.LINK_STATUS)) {
        throw new Error(`${what} does not link:\n${gl.getProgramInfoLog(program)}`);
      }
      return program;
    }

    source() {
      return this.data.shader.replace(this.data.mark, defines(this.data.options, this.setting));
    }

    program() {
      const text = this.source();
      if (!(text in this.programs)) this.programs[text] = this.link(this.data.vertex, text, "the scene's shader");
      this.lastSource = text;
      return this.programs[text];
    }

    render() {  // the scene into the float targets, with the current setting and view
      const gl = this.gl;
      const program = this.program();
      gl.useProgram(program);
      const values = Object.assign({}, this.uniforms, this.knobUniforms());
      for (const [name, value] of Object.entries(values)) {
        const at = gl.getUniformLocation(program, name);
        if (at === null) continue;  // the compiler drops uniforms the shader does not use
        if (Array.isArray(value)) (value.length === 3 ? gl.uniform3f : gl.uniform2f).call(gl, at, ...value);
        else gl.uniform1f(at, value);
      }
      gl.bindFramebuffer(gl.FRAMEBUFFER, this.fbo);
      gl.viewport(0, 0, this.width, this.height);
      if (this.antialiased()) this.antialias(program);
      else gl.drawArrays(gl.TRIANGLES, 0, 3);
      gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    }

    antialiased() {  // render.samples > 1, switched on, and not while the view is dragged
      return this.data.offsets.length > 1 && this.aa && !this.dragging;
    }

    antialias(program) {  // engines/gl.antialias: one pass per camera.sub_pixels offset (u_jitter), the
      const gl = this.gl;  // colours averaged in linear light; A, Z and steps those of the centre pass
      const jitter = gl.getUniformLocation(program, "u_jitter");
      const size = this.width * this.height * 4;
      const total = new Float64Array(size);
      const pass = new Float32Array(size);
      for (const [du, dv] of this.data.offsets) {
        if (du === 0 && dv === 0) continue;  // the centre pass, drawn last
        gl.uniform2f(jitter, du, dv);
        gl.drawArrays(gl.TRIANGLES, 0, 3);
        gl.readBuffer(gl.COLOR_ATTACHMENT0);
        gl.readPixels(0, 0, this.width, this.height, gl.RGBA, gl.FLOAT, pass);
        for (let k = 0; k < size; k++) total[k] += pass[k];
      }
      gl.uniform2f(jitter, 0, 0);
      gl.drawArrays(gl.TRIANGLES, 0, 3);  // last, so that aux (Z, steps) is the centre ray's
      gl.readBuffer(gl.COLOR_ATTACHMENT0);
      gl.readPixels(0, 0, this.width, this.height, gl.RGBA, gl.FLOAT, pass);
      const centre = Float32Array.from(pass);
      const withCentre = this.data.offsets.some(([du, dv]) => du === 0 && dv === 0);
      const n = this.data.offsets.length;
      for (let k = 0; k < size; k++) {
        if (k % 4 === 3) continue;  // A: the centre ray's
        centre[k] = (total[k] + (withCentre ? pass[k] : 0)) / n;
      }
      gl.bindTexture(gl.TEXTURE_2D, this.textures[0]);
      gl.texSubImage2D(gl.TEXTURE_2D, 0, 0, 0, this.width, this.height, gl.RGBA, gl.FLOAT, centre);
    }

    knobUniforms() {
      const k = this.knobs;
      return {u_epsilon: k.epsilon, u_normal_epsilon: k.normal_epsilon, u_soft_k: k.soft_shadow_k,
              u_relaxation: this.setting.relaxed ? k.relaxation : 1.0};
    }

    draw() {
      if (!this.gl) return;
      const started = performance.now();
      try {
        this.render();
      } catch (err) {
        this.figure.querySelector(".log").textContent = err.message;
        this.figure.classList.add("failed");
        errors.push(`${this.name}: ${err.message}`);
        this.status.textContent = "the shader did not compile: the driver's log is below";
        return;
      }
      const gl = this.gl;
      gl.useProgram(this.display);
      gl.activeTexture(gl.TEXTURE0);
      gl.bindTexture(gl.TEXTURE_2D, this.textures[0]);
      gl.uniform1i(gl.getUniformLocation(this.display, "image"), 0);
      gl.viewport(0, 0, this.canvas.width, this.canvas.height);
      gl.drawArrays(gl.TRIANGLES, 0, 3);
      gl.finish();
      const s = this.setting;
      this.status.textContent = `${s.shading}, max_steps ${s.max_steps}` + (this.data.options.shadows.length > 1
        ? `, shadows ${s.shadows}` : "") + (this.data.options.mirrors ? `, max_bounces ${s.max_bounces}` : "")
        + (s.relaxed ? `, relaxation ${this.knobs.relaxation}` : "")
        + (this.antialiased() ? `, ${this.data.samples} x ${this.data.samples} rays a pixel` : "")
        + ` - ${(performance.now() - started).toFixed(0)} ms`;
    }

    view(position) {  // the camera frame of an orbited position (the same target, up and fov)
      const v = makeView(position, this.data.camera.target, this.data.camera.up);
      const focus = length(sub(this.data.camera.target, position));
      Object.assign(this.uniforms, {u_origin: position, u_right: v.right, u_up: v.up, u_forward: v.forward,
                                    u_focus: focus});
    }

    controls() {
      const canvas = this.canvas;
      let last = null;
      canvas.addEventListener("pointerdown", (e) => {
        last = [e.clientX, e.clientY];
        this.dragging = true;  // one ray a pixel while the view moves
        if (canvas.setPointerCapture && e.pointerId !== undefined) {
          try { canvas.setPointerCapture(e.pointerId); } catch (err) { /* a synthetic pointer */ }
        }
      });
      canvas.addEventListener("pointermove", (e) => {
        if (!last) return;
        this.orbit.drag(e.clientX - last[0], last[1] - e.clientY);
        last = [e.clientX, e.clientY];
        this.view(this.orbit.position);
        this.draw();
      });
      const stop = () => {
        last = null;
        if (this.dragging) {
          this.dragging = false;
          if (this.antialiased()) this.draw();
        }
      };
      canvas.addEventListener("pointerup", stop);
      canvas.addEventListener("pointercancel", stop);
      canvas.addEventListener("wheel", (e) => {
        e.preventDefault();
        this.orbit.zoom(-e.deltaY / 100);
        this.view(this.orbit.position);
        this.draw();
      }, {passive: false});
      const figure = this.figure;
      figure.querySelectorAll("button[data-shading]").forEach((b) => b.addEventListener("click", () => {
        this.setting.shading = b.dataset.shading;
        this.mark();
        this.draw();
      }));
      figure.querySelectorAll("button[data-shadows]").forEach((b) => b.addEventListener("click", () => {
        this.setting.shadows = b.dataset.shadows;
        this.mark();
        this.draw();
      }));
      const aa = figure.querySelector("button.antialias");
      if (aa) {
        aa.addEventListener("click", () => {
          this.aa = !this.aa;
          this.mark();
          this.draw();
        });
      }
      figure.querySelector("button.reset").addEventListener("click", () => {
        this.reset();
        this.draw();
      });
      figure.querySelectorAll("input[data-knob]").forEach((input) => {
        const show = input.parentElement.querySelector("output");
        input.addEventListener("input", () => {
          const name = input.dataset.knob;
          const value = input.dataset.log ? Math.pow(10, Number(input.value)) : Number(input.value);
          if (name === "max_steps" || name === "max_bounces") this.setting[name] = Math.round(value);
          else if (name === "relaxation") {
            this.knobs.relaxation = value;
            this.setting.relaxed = value > 1.0;
          } else this.knobs[name] = value;
          show.textContent = input.dataset.log ? value.toExponential(0) : String(value);
          this.draw();
        });
      });
      this.mark();
    }

    mark() {
      this.figure.querySelectorAll("button[data-shading]").forEach((b) =>
        b.classList.toggle("on", b.dataset.shading === this.setting.shading));
      this.figure.querySelectorAll("button.antialias").forEach((b) => b.classList.toggle("on", this.aa));
      this.figure.querySelectorAll("button[data-shadows]").forEach((b) =>
        b.classList.toggle("on", b.dataset.shadows === this.setting.shadows));
    }

    read() {  // the float pixels at the scene's own view and setting, rows from the bottom
      this.reset();
      this.setting = Object.assign({}, this.data.setting);
      this.knobs = Object.assign({}, this.data.knobs);
      this.aa = true;
      this.mark();
      this.draw();
      return this.pixels();
    }

    pixels() {  // the float pixels as the page shows them now
      const gl = this.gl;
      const out = [];
      gl.bindFramebuffer(gl.FRAMEBUFFER, this.fbo);
      for (let k = 0; k < 2; k++) {
        gl.readBuffer(gl.COLOR_ATTACHMENT0 + k);
        const pixels = new Float32Array(this.width * this.height * 4);
        gl.readPixels(0, 0, this.width, this.height, gl.RGBA, gl.FLOAT, pixels);
        out.push(base64(new Uint8Array(pixels.buffer)));
      }
      gl.bindFramebuffer(gl.FRAMEBUFFER, null);
      return {width: this.width, height: this.height, colour: out[0], aux: out[1]};
    }
  }

  function base64(bytes) {
    let text = "";
    for (let k = 0; k < bytes.length; k += 0x8000) text += String.fromCharCode.apply(null, bytes.subarray(k, k + 0x8000));
    return btoa(text);
  }

  function start() {
    document.querySelectorAll("figure.live").forEach((figure) => {
      const data = JSON.parse(document.getElementById(`scene-${figure.dataset.scene}`).textContent);
      try {
        scenes[data.name] = new Live(figure, data);
      } catch (err) {
        errors.push(`${data.name}: ${err.message}`);
        figure.querySelector(".log").textContent = err.message;
        figure.classList.add("failed");
      }
    });
    document.body.setAttribute("data-live", String(Object.keys(scenes).length));
  }

  window.raymarch = {
    errors: errors,
    scenes: scenes,
    read: (name) => scenes[name].read(),
    pixels: (name) => scenes[name].pixels(),
    source: (name) => scenes[name].lastSource,
    defines: defines,
  };
  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", start);
  else start();
})();
