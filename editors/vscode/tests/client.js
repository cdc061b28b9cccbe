// The part of the client that does not need VS Code: which command starts the server.
"use strict";

const assert = require("assert");
const os = require("os");
const path = require("path");
const { serverCommand } = require("../extension.js");

const ws = ["/work/site"];
assert.deepStrictEqual(serverCommand({ path: "gisdsl", args: ["lsp"] }, ws),
  { command: "gisdsl", args: ["lsp"] }, "a bare command is looked up on PATH");
assert.deepStrictEqual(serverCommand({ path: ".venv/bin/gisdsl", args: ["lsp"] }, ws).command,
  "/work/site/.venv/bin/gisdsl", "a relative path is the workspace folder's");
assert.deepStrictEqual(serverCommand({ path: ".venv/bin/gisdsl" }, []).command,
  ".venv/bin/gisdsl", "without a workspace a relative path stays as written");
assert.deepStrictEqual(serverCommand({ path: "~/bin/gisdsl" }, ws).command,
  path.join(os.homedir(), "bin/gisdsl"), "~ is the home folder");
assert.deepStrictEqual(serverCommand({ path: "  " }, ws),
  { command: "gisdsl", args: ["lsp"] }, "an empty setting falls back to gisdsl lsp");
assert.deepStrictEqual(serverCommand({ path: "/opt/g", args: ["lsp", "--log", 3] }, ws).args,
  ["lsp", "--log", "3"], "arguments are passed as strings");
console.log("client: 6 checks passed");
