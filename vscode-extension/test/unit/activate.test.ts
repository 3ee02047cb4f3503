/**
 * Runs the real extension (src/extension.ts + vscode-languageclient) against the
 * `vscode` stand-in in test/stubs and a fake language server process, to check what
 * a user would see: the error with its two buttons when no server is found, the
 * status bar states, what the server receives, restart, and stop.
 */
import assert from 'node:assert/strict';
import { mkdtempSync, readFileSync, rmSync, existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { after, afterEach, before, describe, it } from 'node:test';

import * as extension from '../../src/extension';
import { recorder, Uri, workspace } from '../stubs/vscode';

const root = resolve(__dirname, '..', '..');
const fakeServer = join(root, 'test', 'fixtures', 'fake-lsp-server.js');

let tmp: string;
let subscriptions: Array<{ dispose(): unknown }> = [];
const savedEnv = { ...process.env };

function context(): any {
  subscriptions = [];
  return {
    subscriptions,
    extensionUri: Uri.file(root),
    extensionPath: root,
    extension: { id: 'gddl-tooling.gddl' },
  };
}

function status(): { text: string; tooltip: unknown } {
  const item = recorder.statusItems.find((i) => i.id === 'gddl.serverStatus');
  assert.ok(item, 'a status bar item was created');
  return item;
}

async function waitFor<T>(what: string, probe: () => T | undefined | false, timeoutMs = 10_000): Promise<T> {
  const start = Date.now();
  for (;;) {
    const v = probe();
    if (v) return v;
    if (Date.now() - start > timeoutMs) throw new Error(`timed out waiting for ${what}`);
    await new Promise((r) => setTimeout(r, 20));
  }
}

function records(file: string): any[] {
  if (!existsSync(file)) return [];
  return readFileSync(file, 'utf8')
    .split('\n')
    .filter(Boolean)
    .map((l) => JSON.parse(l));
}

before(() => {
  tmp = mkdtempSync(join(tmpdir(), 'gddl-ext-test-'));
});

afterEach(async () => {
  await extension.deactivate();
  subscriptions.forEach((d) => d.dispose());
  recorder.reset();
  process.env = { ...savedEnv };
});

after(() => rmSync(tmp, { recursive: true, force: true }));

describe('activation', () => {
  it('shows an error with "Open Settings" and "Show Install Instructions" when no server is found', async () => {
    workspace.workspaceFolders = [{ uri: Uri.file(tmp), name: 'ws', index: 0 }];
    process.env.PATH = join(tmp, 'empty-bin');
    await extension.activate(context());

    assert.equal(recorder.errors.length, 1);
    const [error] = recorder.errors;
    assert.match(error.message, /gddl-lsp/);
    assert.deepEqual(error.items, ['Open Settings', 'Show Install Instructions']);
    assert.equal(status().text, '$(error) GDDL');
    assert.ok(recorder.output.some((l) => l.includes(join(tmp, '.venv', 'bin', 'gddl-lsp'))), 'output lists the searched paths');
    assert.ok(recorder.commands.has('gddl.restartServer'));
    assert.ok(recorder.commands.has('gddl.showOutput'));
  });

  it('opens the install instructions or the settings from that error', async () => {
    workspace.workspaceFolders = [];
    process.env.PATH = join(tmp, 'empty-bin');
    recorder.respond = 'Show Install Instructions';
    await extension.activate(context());
    const preview = await waitFor('the README preview', () => recorder.executed.find((c) => c[0] === 'markdown.showPreview'));
    assert.equal((preview[1] as Uri).fsPath, join(root, 'README.md'));

    await extension.deactivate();
    recorder.executed = [];
    recorder.respond = 'Open Settings';
    await recorder.commands.get('gddl.restartServer')!();
    const settings = await waitFor('the settings editor', () =>
      recorder.executed.find((c) => c[0] === 'workbench.action.openSettings'),
    );
    assert.match(String(settings[1]), /gddl-tooling\.gddl/);
  });

  it('starts the server, sends the normalized settings, answers workspace/configuration, restarts and stops', async () => {
    const log = join(tmp, 'run.jsonl');
    process.env.FAKE_LSP_RECORD = log;
    workspace.workspaceFolders = [{ uri: Uri.file(tmp), name: 'ws', index: 0 }];
    recorder.settings = {
      'gddl.server.command': [process.execPath, fakeServer, '--stdio'],
      'gddl.plan.samples': 0,
      'gddl.plan.seed': 7,
    };
    await extension.activate(context());
    assert.equal(status().text, '$(check) GDDL');
    assert.deepEqual(recorder.errors, []);

    const init = records(log).find((r) => r.received?.method === 'initialize');
    assert.ok(init, 'the server got initialize');
    assert.deepEqual(init.received.params.initializationOptions, {
      server: { command: [process.execPath, fakeServer, '--stdio'], pythonPath: null },
      trace: { server: 'off' },
      plan: { samples: 1, seed: 7 },
      diagnostics: { debounceMs: 300 },
    });
    assert.deepEqual(records(log)[0].argv, [fakeServer, '--stdio'].slice(1));

    const answer = await waitFor('the configuration answer', () =>
      records(log).find((r) => r.received?.id === 'cfg-1' && 'result' in r.received),
    );
    assert.deepEqual(answer.received.result, [
      {
        server: { command: [process.execPath, fakeServer, '--stdio'], pythonPath: null },
        trace: { server: 'off' },
        plan: { samples: 1, seed: 7 },
        diagnostics: { debounceMs: 300 },
      },
      { samples: 1, seed: 7 },
    ]);

    await recorder.commands.get('gddl.restartServer')!();
    assert.equal(records(log).filter((r) => r.started).length, 2, 'a second server process was started');
    assert.ok(records(log).some((r) => r.received?.method === 'shutdown'), 'the first one was shut down');
    assert.equal(status().text, '$(check) GDDL');

    await extension.deactivate();
    await waitFor('both servers told to exit', () => records(log).filter((r) => r.received?.method === 'exit').length === 2);
    assert.equal(status().text, '$(circle-slash) GDDL');
  });

  it('restarts a crashing server four times, then reports it as failed', async () => {
    const log = join(tmp, 'crash.jsonl');
    process.env.FAKE_LSP_RECORD = log;
    process.env.FAKE_LSP_CRASH = 'after-init';
    recorder.settings = { 'gddl.server.command': [process.execPath, fakeServer] };
    await extension.activate(context());
    await waitFor('the failed state', () => status().text === '$(error) GDDL');
    await waitFor('an error message', () => recorder.errors.length > 0);
    assert.equal(records(log).filter((r) => r.started).length, 5, 'started once and restarted four times');
    assert.equal(recorder.errors.length, 1);
    assert.match(recorder.errors[0].message, /crashed 5 times/);
    assert.deepEqual(recorder.errors[0].items, ['Show Output', 'Open Settings', 'Restart Server']);
  });

  it('explains a configured command that does not exist', async () => {
    recorder.settings = { 'gddl.server.command': [join(tmp, 'no-such-gddl-lsp'), '--stdio'] };
    await extension.activate(context());
    assert.equal(status().text, '$(error) GDDL');
    await waitFor('an error message', () => recorder.errors.find((e) => e.message.includes('no-such-gddl-lsp')));
    const mine = recorder.errors.find((e) => e.message.includes('no-such-gddl-lsp'))!;
    assert.match(mine.message, /gddl\.server\.command/);
    assert.deepEqual(mine.items, ['Show Output', 'Open Settings', 'Restart Server']);
  });
});
