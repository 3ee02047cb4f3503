import assert from 'node:assert/strict';
import { describe, it } from 'node:test';

import {
  executableNames,
  expandVariables,
  formatCommandLine,
  ResolveInput,
  resolveServerCommand,
  ServerCommand,
  ServerNotFound,
  venvBinDir,
} from '../../src/serverCommand';

/** A resolver input over a fake file system holding exactly `files`. */
function input(overrides: Partial<ResolveInput> & { files?: string[] } = {}): ResolveInput {
  const files = new Set(overrides.files ?? []);
  return {
    command: null,
    pythonPath: null,
    pythonExtensionInterpreter: null,
    workspaceFolders: ['/ws'],
    env: { PATH: '/usr/local/bin:/usr/bin', HOME: '/home/ada' },
    platform: 'linux',
    isExecutable: (f) => files.has(f),
    ...overrides,
  };
}

function ok(r: ReturnType<typeof resolveServerCommand>): ServerCommand {
  assert.equal(r.ok, true, `expected a command, got: ${JSON.stringify(r)}`);
  return r as ServerCommand;
}

function notFound(r: ReturnType<typeof resolveServerCommand>): ServerNotFound {
  assert.equal(r.ok, false, `expected nothing found, got: ${JSON.stringify(r)}`);
  return r as ServerNotFound;
}

describe('resolveServerCommand', () => {
  it('uses gddl.server.command as given, before anything else', () => {
    const r = ok(
      resolveServerCommand(
        input({
          command: ['/opt/gddl/bin/gddl-lsp', '--stdio', '--log-level', 'debug'],
          pythonPath: '/usr/bin/python3',
          files: ['/ws/.venv/bin/gddl-lsp', '/usr/bin/gddl-lsp'],
        }),
      ),
    );
    assert.equal(r.command, '/opt/gddl/bin/gddl-lsp');
    assert.deepEqual(r.args, ['--stdio', '--log-level', 'debug']);
    assert.equal(r.source, 'setting');
    assert.equal(r.cwd, '/ws');
  });

  it('does not check that the configured command exists (the start error reports it)', () => {
    const r = ok(resolveServerCommand(input({ command: ['does-not-exist'] })));
    assert.equal(r.command, 'does-not-exist');
    assert.deepEqual(r.args, []);
  });

  it('expands ${workspaceFolder} and ~ in the configured command', () => {
    const r = ok(resolveServerCommand(input({ command: ['${workspaceFolder}/.venv/bin/gddl-lsp', '--stdio', '--log=~/x'] })));
    assert.equal(r.command, '/ws/.venv/bin/gddl-lsp');
    assert.deepEqual(r.args, ['--stdio', '--log=~/x']);
    const home = ok(resolveServerCommand(input({ command: ['~/bin/gddl-lsp'] })));
    assert.equal(home.command, '/home/ada/bin/gddl-lsp');
  });

  it('runs `<python> -m server --stdio` for gddl.server.pythonPath', () => {
    const r = ok(resolveServerCommand(input({ pythonPath: '~/venvs/gddl/bin/python', files: ['/usr/bin/gddl-lsp'] })));
    assert.equal(r.command, '/home/ada/venvs/gddl/bin/python');
    assert.deepEqual(r.args, ['-m', 'server', '--stdio']);
    assert.equal(r.source, 'pythonPath');
  });

  it("prefers gddl-lsp next to the Python extension's interpreter", () => {
    const r = ok(
      resolveServerCommand(
        input({
          pythonExtensionInterpreter: '/home/ada/.conda/envs/gddl/bin/python',
          files: ['/home/ada/.conda/envs/gddl/bin/gddl-lsp', '/ws/.venv/bin/gddl-lsp', '/usr/bin/gddl-lsp'],
        }),
      ),
    );
    assert.equal(r.command, '/home/ada/.conda/envs/gddl/bin/gddl-lsp');
    assert.deepEqual(r.args, ['--stdio']);
    assert.equal(r.source, 'pythonExtension');
  });

  it("falls through when the Python extension's environment has no gddl-lsp", () => {
    const r = ok(
      resolveServerCommand(input({ pythonExtensionInterpreter: '/usr/bin/python3.11', files: ['/ws/.venv/bin/gddl-lsp'] })),
    );
    assert.equal(r.source, 'venv');
  });

  it("finds gddl-lsp in a workspace folder's .venv before PATH", () => {
    const r = ok(resolveServerCommand(input({ workspaceFolders: ['/a', '/b'], files: ['/b/.venv/bin/gddl-lsp', '/usr/bin/gddl-lsp'] })));
    assert.equal(r.command, '/b/.venv/bin/gddl-lsp');
    assert.deepEqual(r.args, ['--stdio']);
    assert.equal(r.source, 'venv');
    assert.equal(r.cwd, '/a', 'the process runs in the first workspace folder');
  });

  it('skips the workspace .venv in an untrusted workspace', () => {
    const r = ok(
      resolveServerCommand(input({ searchWorkspaceVenv: false, files: ['/ws/.venv/bin/gddl-lsp', '/usr/bin/gddl-lsp'] })),
    );
    assert.equal(r.command, '/usr/bin/gddl-lsp');
    assert.equal(r.source, 'path');
  });

  it('searches PATH in order', () => {
    const r = ok(resolveServerCommand(input({ files: ['/usr/bin/gddl-lsp', '/usr/local/bin/gddl-lsp'] })));
    assert.equal(r.command, '/usr/local/bin/gddl-lsp');
    assert.equal(r.source, 'path');
  });

  it('reports every place it looked when nothing is found', () => {
    const r = notFound(resolveServerCommand(input({ pythonExtensionInterpreter: '/opt/py/bin/python' })));
    assert.deepEqual(r.searched, [
      '/opt/py/bin/gddl-lsp',
      '/ws/.venv/bin/gddl-lsp',
      '/usr/local/bin/gddl-lsp',
      '/usr/bin/gddl-lsp',
    ]);
    assert.match(r.message, /gddl-lsp/);
    assert.match(r.message, /gddl\.server\.command/);
    assert.match(r.message, /gddl\.server\.pythonPath/);
  });

  it('works without workspace folders or PATH', () => {
    const r = notFound(resolveServerCommand(input({ workspaceFolders: [], env: {} })));
    assert.deepEqual(r.searched, []);
    const withCommand = ok(resolveServerCommand(input({ workspaceFolders: [], command: ['gddl-lsp', '--stdio'] })));
    assert.equal(withCommand.cwd, undefined);
  });

  it('uses Scripts\\ and PATHEXT on Windows', () => {
    const r = ok(
      resolveServerCommand(
        input({
          platform: 'win32',
          workspaceFolders: ['C:\\ws'],
          env: { PATH: 'C:\\Python\\Scripts;C:\\Windows', PATHEXT: '.EXE;.CMD' },
          files: ['C:\\ws\\.venv\\Scripts\\gddl-lsp.exe'],
        }),
      ),
    );
    assert.equal(r.command, 'C:\\ws\\.venv\\Scripts\\gddl-lsp.exe');
    const onPath = ok(
      resolveServerCommand(
        input({
          platform: 'win32',
          workspaceFolders: [],
          env: { Path: '"C:\\Program Files\\Python\\Scripts";C:\\Windows', PATHEXT: '.EXE;.CMD' },
          files: ['C:\\Program Files\\Python\\Scripts\\gddl-lsp.cmd'],
        }),
      ),
    );
    assert.equal(onPath.command, 'C:\\Program Files\\Python\\Scripts\\gddl-lsp.cmd');
  });
});

describe('helpers', () => {
  it('expandVariables', () => {
    const ctx = { workspaceFolders: ['/ws'], env: { HOME: '/h', GDDL_HOME: '/g' } };
    assert.equal(expandVariables('${workspaceFolder}/x', ctx), '/ws/x');
    assert.equal(expandVariables('${userHome}/x', ctx), '/h/x');
    assert.equal(expandVariables('${env:GDDL_HOME}/bin', ctx), '/g/bin');
    assert.equal(expandVariables('${env:UNSET}/bin', ctx), '/bin');
    assert.equal(expandVariables('~', ctx), '/h');
    assert.equal(expandVariables('a~b', ctx), 'a~b');
    assert.equal(expandVariables('${workspaceFolder}', { workspaceFolders: [], env: {} }), '${workspaceFolder}');
  });

  it('executableNames and venvBinDir', () => {
    assert.deepEqual(executableNames('gddl-lsp', 'linux', {}), ['gddl-lsp']);
    assert.deepEqual(executableNames('gddl-lsp', 'win32', { PATHEXT: '.EXE;.BAT' }), ['gddl-lsp.exe', 'gddl-lsp.bat', 'gddl-lsp']);
    assert.equal(venvBinDir('/ws/.venv', 'darwin'), '/ws/.venv/bin');
    assert.equal(venvBinDir('C:\\ws\\.venv', 'win32'), 'C:\\ws\\.venv\\Scripts');
  });

  it('formatCommandLine quotes words with spaces', () => {
    assert.equal(formatCommandLine('/a b/python', ['-m', 'server', '--stdio']), '"/a b/python" -m server --stdio');
  });
});
