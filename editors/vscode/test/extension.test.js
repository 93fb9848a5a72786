// extension.js against stand-ins for `vscode` and `vscode-languageclient/node` (the real ones
// need a running VS Code): what it starts, with which settings, and when it restarts.
// Run: node --test editors/vscode/test/
'use strict';

const test = require('node:test');
const assert = require('node:assert');
const Module = require('node:module');

function fakes(settings) {
  const log = { clients: [], errors: [], listeners: [], commands: {} };
  const vscode = {
    workspace: {
      getConfiguration: (section) => {
        assert.strictEqual(section, 'taskc');
        return { get: (key) => settings[key] };
      },
      createFileSystemWatcher: (glob) => ({ glob }),
      onDidChangeConfiguration: (listener) => {
        log.listeners.push(listener);
        return { dispose() {} };
      },
    },
    window: {
      createOutputChannel: (name) => ({ name, dispose() {} }),
      showErrorMessage: (message) => log.errors.push(message),
    },
    commands: {
      registerCommand: (name, f) => {
        log.commands[name] = f;
        return { dispose() {} };
      },
    },
  };
  class LanguageClient {
    constructor(id, name, server, client) {
      Object.assign(this, { id, name, server, client, running: false });
      log.clients.push(this);
    }
    async start() {
      if (settings.path === 'missing') throw new Error('spawn missing ENOENT');
      this.running = true;
    }
    async stop() {
      this.running = false;
    }
  }
  const languageclient = { LanguageClient, TransportKind: { stdio: 0 } };
  return { vscode, languageclient, log };
}

/** Loads a fresh extension.js with `vscode` and the client library replaced. */
function load(settings) {
  const f = fakes(settings);
  const original = Module._load;
  Module._load = function (request, parent, isMain) {
    if (request === 'vscode') return f.vscode;
    if (request === 'vscode-languageclient/node') return f.languageclient;
    return original.call(this, request, parent, isMain);
  };
  const path = require.resolve('../extension.js');
  delete require.cache[path];
  try {
    return { extension: require(path), ...f };
  } finally {
    Module._load = original;
  }
}

const context = () => ({ subscriptions: [] });

test('starts `taskc.path lsp taskc.args` over stdio for task documents', async () => {
  const settings = { path: '/opt/taskc/bin/taskc', args: ['--verbose'] };
  const { extension, log } = load(settings);
  await extension.activate(context());
  assert.strictEqual(log.clients.length, 1);
  const c = log.clients[0];
  assert.deepStrictEqual(c.server.run, {
    command: '/opt/taskc/bin/taskc',
    args: ['lsp', '--verbose'],
    transport: 0,
  });
  assert.deepStrictEqual(
    c.client.documentSelector.map((s) => s.language),
    ['task', 'task'],
  );
  assert.ok(c.running);
  assert.deepStrictEqual(log.errors, []);
  assert.deepStrictEqual(c.client.initializationOptions, { model: 'bundled' });
});

test('the scene and model reach the server as initializationOptions', async () => {
  const settings = { scene: 'grasp', model: 'kinematic' };
  const { extension, log } = load(settings);
  await extension.activate(context());
  assert.deepStrictEqual(log.clients[0].client.initializationOptions, {
    scene: 'grasp',
    model: 'kinematic',
  });
  settings.scene = '';
  for (const l of log.listeners) await l({ affectsConfiguration: (k) => k === 'taskc.scene' });
  assert.strictEqual(log.clients.length, 2);
  assert.deepStrictEqual(log.clients[1].client.initializationOptions, { model: 'kinematic' });
});

test('defaults to `taskc` on PATH', async () => {
  const { extension, log } = load({});
  await extension.activate(context());
  assert.strictEqual(log.clients[0].server.run.command, 'taskc');
  assert.deepStrictEqual(log.clients[0].server.run.args, ['lsp']);
});

test('a changed path restarts the server; other settings do not', async () => {
  const settings = { path: 'taskc' };
  const { extension, log } = load(settings);
  await extension.activate(context());
  settings.path = '/new/taskc';
  for (const l of log.listeners) await l({ affectsConfiguration: (k) => k === 'editor.fontSize' });
  assert.strictEqual(log.clients.length, 1);
  for (const l of log.listeners) await l({ affectsConfiguration: (k) => k === 'taskc.path' });
  assert.strictEqual(log.clients.length, 2);
  assert.ok(!log.clients[0].running);
  assert.strictEqual(log.clients[1].server.run.command, '/new/taskc');
  await log.commands['taskc.restartServer']();
  assert.strictEqual(log.clients.length, 3);
  await extension.deactivate();
  assert.ok(!log.clients[2].running);
});

test('a server that cannot start is an error message naming the setting', async () => {
  const { extension, log } = load({ path: 'missing' });
  await extension.activate(context());
  assert.strictEqual(log.errors.length, 1);
  assert.match(log.errors[0], /missing lsp.*ENOENT.*taskc\.path/);
});

test('package.json declares the setting, the command and the entry point', () => {
  const pkg = require('../package.json');
  assert.strictEqual(pkg.main, './extension.js');
  assert.strictEqual(pkg.contributes.configuration.properties['taskc.path'].default, 'taskc');
  assert.deepStrictEqual(
    pkg.contributes.commands.map((c) => c.command),
    ['taskc.restartServer'],
  );
  assert.ok(pkg.dependencies['vscode-languageclient']);
});
