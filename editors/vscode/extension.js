// The gisdsl extension: .gis highlighting and language configuration come from package.json;
// this file only starts the language server, `gisdsl lsp` over stdio, and keeps it running.
"use strict";

const os = require("os");
const path = require("path");

let vscode; // required lazily so that tests/client.js can load serverCommand without VS Code
let client;
let output;

/** The command that starts the server, from the settings: `gisdsl.server.path` may be a
 *  command on PATH (`gisdsl`), an absolute path, `~/...`, or a path relative to the first
 *  workspace folder (`.venv/bin/gisdsl`). */
function serverCommand(settings, workspaceFolders) {
  let command = (settings.path || "gisdsl").trim() || "gisdsl";
  if (command.startsWith("~/") || command === "~") {
    command = path.join(os.homedir(), command.slice(1));
  } else if (!path.isAbsolute(command) && command.includes("/") && workspaceFolders.length) {
    command = path.resolve(workspaceFolders[0], command);
  }
  const args = Array.isArray(settings.args) ? settings.args.map(String) : ["lsp"];
  return { command, args };
}

function settings() {
  const config = vscode.workspace.getConfiguration("gisdsl");
  return {
    enabled: config.get("server.enabled", true),
    path: config.get("server.path", "gisdsl"),
    args: config.get("server.args", ["lsp"]),
  };
}

async function start() {
  const current = settings();
  if (!current.enabled) {
    return;
  }
  const { LanguageClient } = require("vscode-languageclient/node");
  const folders = (vscode.workspace.workspaceFolders || []).map((f) => f.uri.fsPath);
  const { command, args } = serverCommand(current, folders);
  const serverOptions = { command, args, options: { cwd: folders[0] } };
  const clientOptions = {
    documentSelector: [
      { scheme: "file", language: "gis" },
      { scheme: "untitled", language: "gis" },
    ],
    outputChannel: output,
    traceOutputChannel: output,
  };
  client = new LanguageClient("gisdsl", "gisdsl language server", serverOptions, clientOptions);
  try {
    await client.start();
  } catch (err) {
    client = undefined;
    const message = err && err.message ? err.message : String(err);
    vscode.window.showWarningMessage(
      `gisdsl: the language server did not start (\`${command} ${args.join(" ")}\`: ${message}). ` +
        "Highlighting still works; set `gisdsl.server.path` to the gisdsl executable " +
        "(e.g. .venv/bin/gisdsl), or turn the server off with `gisdsl.server.enabled`."
    );
  }
}

async function stop() {
  if (client) {
    const running = client;
    client = undefined;
    await running.stop();
  }
}

async function restart() {
  await stop();
  await start();
}

function activate(context) {
  vscode = require("vscode");
  output = vscode.window.createOutputChannel("gisdsl");
  context.subscriptions.push(
    output,
    vscode.commands.registerCommand("gisdsl.restartServer", restart),
    vscode.workspace.onDidChangeConfiguration((event) => {
      if (event.affectsConfiguration("gisdsl.server")) {
        restart();
      }
    })
  );
  return start();
}

function deactivate() {
  return stop();
}

module.exports = { activate, deactivate, serverCommand };
