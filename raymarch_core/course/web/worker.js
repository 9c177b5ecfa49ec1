// The exercise panel's Web Worker: Pyodide with raymarch_core in it, running the project's
// own grader (raymarch_core/course/inpage.py) on the editor's text.  The page's main thread
// (exercise.js) holds the time limit: it terminates this worker when an answer hangs and
// starts a fresh one, which replays what this one said and grades the rest.
//
// Messages in:  {lesson, text, width, height, replay, seconds}   (replay: a JSON list of streams)
// Messages out: {ready} once; {said, child} while grading; {result} or {error} at the end.
import { loadPyodide } from "./pyodide/pyodide.mjs";

async function start() {
  const pyodide = await loadPyodide({ indexURL: new URL("./pyodide/", import.meta.url).href });
  const zip = await fetch(new URL("./raymarch.zip", import.meta.url));
  if (!zip.ok) throw new Error(`raymarch.zip: ${zip.status} ${zip.statusText}`);
  pyodide.unpackArchive(await zip.arrayBuffer(), "zip", { extractDir: "/home/pyodide/raymarch" });
  pyodide.runPython("import sys; sys.path.insert(0, '/home/pyodide/raymarch')\n"
                    + "from raymarch_core.course.inpage import page_check");
  return pyodide;
}

const ready = start().then(
  (pyodide) => { postMessage(JSON.stringify({ ready: true })); return pyodide; },
  (err) => { postMessage(JSON.stringify({ failed: String(err && err.message || err) })); return null; });

onmessage = async (event) => {
  const pyodide = await ready;
  if (pyodide === null) return;
  const job = event.data;
  try {
    const check = pyodide.globals.get("page_check");
    const result = check(job.lesson, job.text, job.width, job.height, job.replay || "", job.seconds);
    check.destroy();
    postMessage(JSON.stringify({ result: JSON.parse(result) }));
  } catch (err) {
    postMessage(JSON.stringify({ error: String(err && err.message || err) }));
  }
};
