// The exercise panel's Web Worker: Pyodide with raymarch_core in it, running the project's
// own grader (raymarch_core/course/inpage.py) on the editor's text.  The page's main thread
// (exercise.js) holds the time limit: it terminates this worker when an answer hangs and
// starts a fresh one, which replays what this one said and grades the rest.
//
// Messages in:  {lesson, text, width, height, replay, seconds}   (replay: a JSON list of streams)
//               or {marcher: a JSON object of each lesson's saved text}
// Messages out: {ready, times} once; {said, child} while grading; {result} at the end, or {died}
//               when the Python itself ended;
//               {marcher: {text} or {error}} for "Download all".
import { loadPyodide } from "./pyodide/pyodide.mjs";

const times = {};  // ms from the worker's start to each stage (window.raymarch.workerTimes)
const mark = (stage) => { times[stage] = Math.round(performance.now()); };

async function checked() {
  // Every Pyodide file present and as the build wrote it (manifest.json: SHA-256 of each),
  // since a missing or damaged one makes loadPyodide hang rather than fail.
  const base = new URL("./pyodide/", import.meta.url);
  const manifest = await fetch(new URL("manifest.json", base));
  if (!manifest.ok) throw new Error(`pyodide/manifest.json: ${manifest.status} ${manifest.statusText}`);
  await Promise.all(Object.entries(await manifest.json()).map(async ([name, digest]) => {
    const response = await fetch(new URL(name, base));
    if (!response.ok) throw new Error(`pyodide/${name}: ${response.status} ${response.statusText}`);
    const hash = await crypto.subtle.digest("SHA-256", await response.arrayBuffer());
    const hex = [...new Uint8Array(hash)].map((b) => b.toString(16).padStart(2, "0")).join("");
    if (hex !== digest) throw new Error(`pyodide/${name}: its checksum does not match the build's`);
  }));
  mark("checked");
}

async function start() {
  // The checksums, Pyodide's start and raymarch.zip's download run at once: a failed check
  // rejects the whole at once, even while a damaged Pyodide leaves loadPyodide waiting
  const check = checked();
  const zip = fetch(new URL("./raymarch.zip", import.meta.url)).then(async (response) => {
    if (!response.ok) throw new Error(`raymarch.zip: ${response.status} ${response.statusText}`);
    return response.arrayBuffer();
  });
  const load = loadPyodide({ indexURL: new URL("./pyodide/", import.meta.url).href }).then((py) => {
    mark("loaded");
    return py;
  });
  const [pyodide, archive] = await Promise.all([load, zip, check]);
  pyodide.unpackArchive(archive, "zip", { extractDir: "/home/pyodide/raymarch" });
  mark("unpacked");
  pyodide.runPython("import sys; sys.path.insert(0, '/home/pyodide/raymarch')\n"
                    + "from raymarch_core.course.inpage import page_check, page_marcher");
  mark("imported");
  return pyodide;
}

const ready = start().then(
  (pyodide) => { postMessage(JSON.stringify({ ready: true, times })); return pyodide; },
  (err) => { postMessage(JSON.stringify({ failed: String(err && err.message || err) })); return null; });

onmessage = async (event) => {
  const pyodide = await ready;
  if (pyodide === null) return;
  const job = event.data;
  if (job.marcher !== undefined) {  // "Download all": every lesson's saved text, one mymarcher.py
    const marcher = pyodide.globals.get("page_marcher");
    postMessage(JSON.stringify({ marcher: JSON.parse(marcher(job.marcher)) }));
    marcher.destroy();
    return;
  }
  try {
    const check = pyodide.globals.get("page_check");
    const result = check(job.lesson, job.text, job.width, job.height, job.replay || "", job.seconds);
    check.destroy();
    postMessage(JSON.stringify({ result: JSON.parse(result) }));
  } catch (err) {
    // page_check answers for everything the learner's code raises: what reaches here ended
    // this worker's Python itself (os._exit, a WebAssembly trap), which the page says as a
    // died grader's process, as the command says a died child
    postMessage(JSON.stringify({ died: String(err && err.message || err) }));
  }
};
