// Starts `fz lsp` for .fz, .fis, .fcl and .fll files (the executable is the `fz.server.path` setting).
const vscode = require("vscode");
const { LanguageClient } = require("vscode-languageclient/node");

let client;

function activate(context) {
  const command = vscode.workspace.getConfiguration("fz").get("server.path", "fz");
  const server = { command, args: ["lsp"] };
  client = new LanguageClient(
    "fz",
    "fz language server",
    { run: server, debug: server },
    {
      documentSelector: [
        { scheme: "file", language: "fz" },
        { scheme: "file", language: "fis" },
        { scheme: "file", language: "fcl" },
        { scheme: "file", language: "fll" },
      ],
    }
  );
  context.subscriptions.push({ dispose: () => client && client.stop() });
  return client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
