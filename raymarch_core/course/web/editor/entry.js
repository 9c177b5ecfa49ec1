export { EditorView, basicSetup } from "codemirror";
export { python } from "@codemirror/lang-python";
export { EditorState } from "@codemirror/state";
export { indentUnit } from "@codemirror/language";
export { keymap } from "@codemirror/view";
export { indentWithTab } from "@codemirror/commands";
