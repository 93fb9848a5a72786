// The VS Code client of `taskc lsp`: starts the server over stdio for `.task` files and
// restarts it when `taskc.path`, `taskc.args`, `taskc.scene` or `taskc.model` change. Plain
// JavaScript, so the extension needs no build step; `vscode-languageclient` does the protocol.
'use strict';

const vscode = require('vscode');
const { LanguageClient, TransportKind } = require('vscode-languageclient/node');

/** @type {LanguageClient | undefined} */
let client;

/** The server's command from the settings: `taskc.path lsp taskc.args...`. */
function serverOptions() {
  const config = vscode.workspace.getConfiguration('taskc');
  const command = config.get('path') || 'taskc';
  const args = ['lsp', ...(config.get('args') || [])];
  const run = { command, args, transport: TransportKind.stdio };
  return { run, debug: run };
}

/** `initializationOptions`: the scene and model the server's run-time checks assume. */
function initializationOptions() {
  const config = vscode.workspace.getConfiguration('taskc');
  const options = { model: config.get('model') || 'bundled' };
  const scene = config.get('scene');
  if (scene) options.scene = scene;
  return options;
}

/** Settings whose change restarts the server. */
const RESTART = ['taskc.path', 'taskc.args', 'taskc.scene', 'taskc.model'];

async function start(context) {
  const output = vscode.window.createOutputChannel('taskc');
  context.subscriptions.push(output);
  client = new LanguageClient('taskc', 'taskc', serverOptions(), {
    documentSelector: [
      { scheme: 'file', language: 'task' },
      { scheme: 'untitled', language: 'task' },
    ],
    outputChannel: output,
    initializationOptions: initializationOptions(),
    synchronize: {
      // DMP files and `use`d modules change what a `.task` file means.
      fileEvents: vscode.workspace.createFileSystemWatcher('**/*.{task,dmp.json}'),
    },
  });
  try {
    await client.start();
  } catch (e) {
    const path = vscode.workspace.getConfiguration('taskc').get('path');
    vscode.window.showErrorMessage(
      `taskc: could not start \`${path} lsp\` (${e && e.message ? e.message : e}). ` +
        'Set `taskc.path` to the taskc executable.',
    );
  }
}

async function stop() {
  if (client) {
    const c = client;
    client = undefined;
    try {
      await c.stop();
    } catch (_) {
      // A server that never started cannot stop.
    }
  }
}

/** @param {vscode.ExtensionContext} context */
async function activate(context) {
  context.subscriptions.push(
    vscode.commands.registerCommand('taskc.restartServer', async () => {
      await stop();
      await start(context);
    }),
    vscode.workspace.onDidChangeConfiguration(async (event) => {
      if (RESTART.some((key) => event.affectsConfiguration(key))) {
        await stop();
        await start(context);
      }
    }),
  );
  await start(context);
}

function deactivate() {
  return stop();
}

module.exports = { activate, deactivate };
