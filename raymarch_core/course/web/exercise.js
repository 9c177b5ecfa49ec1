// The exercise panel of a lesson page: an editor holding the learner's exercise.py, a Check
// button that runs the project's grader in a Web Worker (worker.js, Pyodide), the verdict
// as `raymarch lesson N --check` prints it, and the check picture beside the reference.
//
// window.raymarch.check(lesson, text) -> Promise of {text, status, pictures, size, functions}
// is the entry point for scripts and tests; the Check button calls it.
import { EditorView, basicSetup, python, EditorState, indentUnit, keymap, indentWithTab } from "./editor.js";

const panel = document.querySelector("section.exercise");
const raymarch = (window.raymarch = window.raymarch || {});
const limit = () => Number(panel && panel.dataset.seconds) || 10;  // the grader's seconds, as the command's
const START = 30;  // seconds for the worker's Python to start a check (sandbox.START_SECONDS)
const LOAD = 180;  // seconds for Pyodide to load at all
const MAX_TEXT = 1 << 20;  // a saved answer longer than this is not an answer
const key = (lesson) => `raymarch:lesson:${lesson}`;

// --- the worker, and the time limit held here ----------------------------------------------

let worker = null;
let workerReady = null;

function freshWorker() {
  if (worker) worker.terminate();
  const early = window.raymarchWorker;  // the one the page's head started (workbook.EARLY_WORKER)
  window.raymarchWorker = null;
  worker = early || new Worker(new URL("./worker.js", import.meta.url), { type: "module" });
  const started = early ? early.started : Math.round(performance.now());  // ms after navigation began
  workerReady = new Promise((resolve, reject) => {
    const late = setTimeout(() => reject(new Error(`the grader did not load in this page within ${LOAD} s`)),
                            LOAD * 1000);
    worker.onmessage = (event) => {
      clearTimeout(late);
      const message = JSON.parse(event.data);
      if (message.ready) {
        raymarch.workerTimes = { ...message.times, started };
        resolve(worker);
      }
      else if (message.failed) reject(new Error(`the grader did not load in this page: ${message.failed}`));
    };
    worker.onerror = (event) => reject(new Error(`the grader did not load in this page: ${event.message || "an error"}`));
    if (early) for (const data of early.early) worker.onmessage({ data });  // said before this module ran
  });
  return workerReady;
}

function once(lesson, text, width, height, streams) {
  // One worker's part of a check: resolves {result} or {stopped: streams} at the time limit.
  return workerReady.then((w) => new Promise((resolve, reject) => {
    let timer = null;
    const expire = (seconds) => {
      clearTimeout(timer);
      timer = setTimeout(() => { w.terminate(); worker = null; resolve({ stopped: streams }); }, seconds * 1000);
    };
    expire(START);
    const died = (how) => {  // the worker's Python ended: a fresh worker says how, where it was
      clearTimeout(timer);
      w.terminate();
      worker = null;
      if (!streams.length) streams.push([]);
      streams[streams.length - 1].push({ died: how });
      resolve({ stopped: streams });
    };
    w.onerror = (event) => { event.preventDefault(); died(event.message || "the worker stopped"); };
    w.onmessage = (event) => {
      const message = JSON.parse(event.data);
      if (message.said) {
        (streams[message.child] = streams[message.child] || []).push(message.said);
        if (message.said.ready) expire(limit() + START);
        else if (message.said.begin) expire(limit());
        else if (message.said.drawing) expire(4 * limit());
      } else if (message.result) {
        clearTimeout(timer);
        resolve({ result: message.result });
      } else if (message.died) {
        died(message.died);
      }
    };
    w.postMessage({ lesson, text, width, height, seconds: limit(),
                    replay: streams.length ? JSON.stringify(streams) : "" });
  }));
}

raymarch.check = async (lesson, text, width = 160, height = 120) => {
  if (!workerReady) freshWorker();
  let streams = [];
  for (let tries = 0; tries < 12; tries++) {
    const got = await once(lesson, text, width, height, streams);
    if (got.result) return got.result;
    streams = got.stopped;  // the answer hung: a fresh worker replays what was said, and goes on
    freshWorker();
  }
  throw new Error("the grader kept being stopped before it could finish");
};

raymarch.marcher = async () => {
  // Every lesson's saved answer (the stubs where there is none) as one mymarcher.py.
  const texts = {};
  for (let n = 1; n <= 6; n++) {
    const text = localStorage.getItem(key(n));
    if (typeof text === "string" && text.length <= MAX_TEXT) texts[n] = text;
  }
  const w = await (workerReady || freshWorker());
  return new Promise((resolve, reject) => {
    const previous = w.onmessage;
    w.onmessage = (event) => {
      const message = JSON.parse(event.data);
      if (!message.marcher) return;
      w.onmessage = previous;
      if (message.marcher.error) reject(new Error(message.marcher.error));
      else resolve(message.marcher.text);
    };
    w.postMessage({ marcher: JSON.stringify(texts) });
  });
};

// --- the panel -------------------------------------------------------------------------------

let notice = "";  // a line that "Ready" must not wipe out: what became of a damaged save

function say(line) {
  const status = panel.querySelector(".exercise-status");
  status.textContent = String(line).split("\n")[0];  // one line, whatever the error said
}

function saved(lesson, stub) {
  // The saved answer, or the stub; a corrupted save is said in one line and kept for download.
  let text = null;
  try {
    text = localStorage.getItem(key(lesson));
  } catch (err) {
    say(`Your saved answer could not be read (${err.message}); the stub is shown.`);
    return stub;
  }
  if (text === null) return stub;
  if (typeof text !== "string" || text.length > MAX_TEXT || text.includes("\u0000")) {
    localStorage.setItem(`${key(lesson)}:corrupted`, String(text).slice(0, MAX_TEXT));
    localStorage.removeItem(key(lesson));
    notice = "Your saved answer was not text (or too large) and was replaced by the stub; "
             + "\"Download the damaged save\" keeps it.";
    say(notice);
    panel.querySelector('[data-do="corrupted"]').hidden = false;
    return stub;
  }
  return text;
}

function download(name, text) {
  const link = document.createElement("a");
  link.href = URL.createObjectURL(new Blob([text], { type: "text/x-python" }));
  link.download = name;
  document.body.append(link);
  link.click();
  link.remove();
}

function tile(canvas, x, y, width, height, base64) {
  const bytes = Uint8ClampedArray.from(atob(base64), (c) => c.charCodeAt(0));
  const image = new ImageData(bytes, width, height);
  const scratch = new OffscreenCanvas(width, height);
  scratch.getContext("2d").putImageData(image, 0, 0);
  const context = canvas.getContext("2d");
  context.imageSmoothingEnabled = false;
  context.drawImage(scratch, x, y, canvas.width / 2, canvas.height / 2);
}

function showPicture(result) {
  const canvas = panel.querySelector("canvas.check-picture");
  const [w, h] = result.size;
  const context = canvas.getContext("2d");
  context.fillStyle = "#282828";
  context.fillRect(0, 0, canvas.width, canvas.height);
  const order = ["reference", "yours", "difference", "steps"];
  order.forEach((name, k) => {
    if (result.pictures[name]) tile(canvas, (k % 2) * canvas.width / 2, Math.floor(k / 2) * canvas.height / 2, w, h,
                                    result.pictures[name]);
  });
}

function progress(lesson, functions) {
  let all = {};
  try { all = JSON.parse(localStorage.getItem("raymarch:progress") || "{}"); } catch (err) { all = {}; }
  all[lesson] = functions;
  localStorage.setItem("raymarch:progress", JSON.stringify(all));
}

function showVerdict(view, text) {
  const pre = panel.querySelector("pre.verdict");
  pre.textContent = "";
  const pattern = /(line (\d+) of exercise\.py|exercise\.py:(\d+))/g;
  let last = 0;
  for (const m of text.matchAll(pattern)) {
    pre.append(text.slice(last, m.index));
    const link = document.createElement("a");
    link.href = "#";
    link.textContent = m[0];
    const number = Number(m[2] || m[3]);
    link.dataset.line = String(number);
    link.addEventListener("click", (event) => { event.preventDefault(); goToLine(view, number); });
    pre.append(link);
    last = m.index + m[0].length;
  }
  pre.append(text.slice(last));
  const error = text.match(/exercise\.py:(\d+): SyntaxError/);
  if (error) goToLine(view, Number(error[1]));
}

function goToLine(view, number) {
  const line = view.state.doc.line(Math.min(Math.max(1, number), view.state.doc.lines));
  view.dispatch({ selection: { anchor: line.from, head: line.to }, scrollIntoView: true });
  view.focus();
}

async function setUp() {
  const lesson = Number(panel.dataset.lesson);
  panel.querySelector(".exercise-body").hidden = false;
  say("Loading the grader (Pyodide)...");
  const starting = freshWorker();  // first: Pyodide's start is the long part, the editor is not
  const stub = await (await fetch("exercise.py")).text();
  let undo = null;
  const view = new EditorView({
    parent: panel.querySelector(".editor"),
    state: EditorState.create({
      doc: saved(lesson, stub),
      extensions: [basicSetup, python(), indentUnit.of("    "), keymap.of([indentWithTab]),
                   EditorView.updateListener.of((update) => {
                     if (update.docChanged) localStorage.setItem(key(lesson), update.state.doc.toString());
                   })],
    }),
  });
  raymarch.editor = view;
  const text = () => view.state.doc.toString();
  const replace = (value) => view.dispatch({ changes: { from: 0, to: view.state.doc.length, insert: value } });
  const buttons = (name) => panel.querySelector(`[data-do="${name}"]`);
  buttons("check").addEventListener("click", async () => {
    buttons("check").disabled = true;
    say("Checking...");
    try {
      const result = await raymarch.check(lesson, text());
      showVerdict(view, result.text);
      showPicture(result);
      progress(lesson, result.functions || {});
      say(result.status === 0 ? "Every function passed." : "Not yet: the verdict below says what differs.");
      raymarch.last = result;
    } catch (err) {
      say(String(err.message || err));
    } finally {
      buttons("check").disabled = false;
    }
  });
  buttons("reset").addEventListener("click", () => {
    undo = text();
    replace(stub);
    buttons("undo").disabled = false;
  });
  buttons("undo").addEventListener("click", () => {
    if (undo !== null) replace(undo);
    undo = null;
    buttons("undo").disabled = true;
  });
  buttons("download").addEventListener("click", () => download("exercise.py", text()));
  buttons("all").addEventListener("click", async () => {
    try {
      download("mymarcher.py", await raymarch.marcher());
    } catch (err) {
      say(String(err.message || err));
    }
  });
  buttons("corrupted").addEventListener("click", () => download("exercise-damaged.py",
                                                                localStorage.getItem(`${key(lesson)}:corrupted`) || ""));
  panel.querySelector('input[type="file"]').addEventListener("change", async (event) => {
    const file = event.target.files[0];
    if (file) replace(await file.text());
  });
  starting.then(() => say(`Ready: edit the functions, then Check.${notice ? ` ${notice}` : ""}`),
                     (err) => say(String(err.message || err)));
}

if (panel) {
  raymarch.panelReady = setUp().catch((err) => say(String(err.message || err)));
}
