/**
 * Decides how to start the GDDL language server.
 *
 * Order (first match wins):
 *  1. `gddl.server.command` — used as given (variables expanded);
 *  2. `gddl.server.pythonPath` — `<python> -m server --stdio`;
 *  3. the interpreter selected in the Python extension, when its environment has a
 *     `gddl-lsp` script next to the interpreter;
 *  4. `gddl-lsp` in `.venv/bin/` (`.venv\Scripts\` on Windows) of a workspace folder
 *     (only in a trusted workspace);
 *  5. `gddl-lsp` on `PATH`.
 * Nothing found is a result, not an exception: the caller shows an error with
 * "Open Settings" / "Show Install Instructions".
 *
 * Pure apart from the injected `isExecutable`: no `vscode` import.
 */

import * as fs from 'node:fs';
import * as path from 'node:path';

export const SERVER_EXECUTABLE = 'gddl-lsp';
export const SERVER_MODULE = 'server';
export const STDIO_FLAG = '--stdio';

export type CommandSource = 'setting' | 'pythonPath' | 'pythonExtension' | 'venv' | 'path';

export interface ResolveInput {
  /** `gddl.server.command`, already split into words, or null. */
  command: string[] | null;
  /** `gddl.server.pythonPath`, or null. */
  pythonPath: string | null;
  /** The Python extension's active interpreter (an executable path), if it told us one. */
  pythonExtensionInterpreter?: string | null;
  /** File-system paths of the workspace folders, first one first. */
  workspaceFolders: readonly string[];
  /**
   * Whether to run a `gddl-lsp` found inside a workspace folder's `.venv` (default true).
   * False in an untrusted workspace: its files must not be executed.
   */
  searchWorkspaceVenv?: boolean;
  /** Environment (PATH, PATHEXT, HOME/USERPROFILE and `${env:NAME}` lookups). */
  env: Readonly<Record<string, string | undefined>>;
  platform: NodeJS.Platform;
  /** True if the path is an existing file that may be executed. */
  isExecutable: (file: string) => boolean;
}

export interface ServerCommand {
  ok: true;
  command: string;
  args: string[];
  source: CommandSource;
  /** Working directory for the process: the first workspace folder, if any. */
  cwd: string | undefined;
  /** Where the command came from, for the output channel. */
  description: string;
}

export interface ServerNotFound {
  ok: false;
  /** Every place that was looked at, in order. */
  searched: string[];
  /** One-paragraph explanation for the error message. */
  message: string;
}

export type Resolution = ServerCommand | ServerNotFound;

/** Expands `${workspaceFolder}`, `${userHome}`, `${env:NAME}` and a leading `~`. */
export function expandVariables(
  value: string,
  ctx: { workspaceFolders: readonly string[]; env: Readonly<Record<string, string | undefined>> },
): string {
  const home = ctx.env.HOME ?? ctx.env.USERPROFILE;
  let out = value.replace(/\$\{(workspaceFolder|userHome|env:([A-Za-z_][A-Za-z0-9_]*))\}/g, (whole, name, envName) => {
    if (name === 'workspaceFolder') return ctx.workspaceFolders[0] ?? whole;
    if (name === 'userHome') return home ?? whole;
    return ctx.env[envName] ?? '';
  });
  if (home && (out === '~' || out.startsWith('~/') || out.startsWith('~\\'))) {
    out = home + out.slice(1);
  }
  return out;
}

function pathApi(platform: NodeJS.Platform): path.PlatformPath {
  return platform === 'win32' ? path.win32 : path.posix;
}

/** Names under which an executable called `base` may exist on this platform. */
export function executableNames(base: string, platform: NodeJS.Platform, env: ResolveInput['env']): string[] {
  if (platform !== 'win32') return [base];
  const exts = (env.PATHEXT ?? '.COM;.EXE;.BAT;.CMD')
    .split(';')
    .map((e) => e.trim().toLowerCase())
    .filter(Boolean);
  return [...exts.map((e) => base + e), base];
}

/** Directory holding a virtual environment's scripts. */
export function venvBinDir(venv: string, platform: NodeJS.Platform): string {
  return pathApi(platform).join(venv, platform === 'win32' ? 'Scripts' : 'bin');
}

function findIn(dir: string, input: ResolveInput, searched: string[]): string | undefined {
  const p = pathApi(input.platform);
  for (const name of executableNames(SERVER_EXECUTABLE, input.platform, input.env)) {
    const candidate = p.join(dir, name);
    searched.push(candidate);
    if (input.isExecutable(candidate)) return candidate;
  }
  return undefined;
}

function pathEntries(input: ResolveInput): string[] {
  const raw = input.env.PATH ?? input.env.Path ?? '';
  const sep = input.platform === 'win32' ? ';' : ':';
  return raw
    .split(sep)
    .map((d) => d.trim().replace(/^"(.*)"$/, '$1'))
    .filter(Boolean);
}

function found(
  command: string,
  args: string[],
  source: CommandSource,
  input: ResolveInput,
  description: string,
): ServerCommand {
  return { ok: true, command, args, source, cwd: input.workspaceFolders[0], description };
}

export function resolveServerCommand(input: ResolveInput): Resolution {
  const ctx = { workspaceFolders: input.workspaceFolders, env: input.env };

  if (input.command && input.command.length > 0) {
    const [program, ...args] = input.command.map((w) => expandVariables(w, ctx));
    return found(program, args, 'setting', input, 'from the setting gddl.server.command');
  }

  if (input.pythonPath) {
    const python = expandVariables(input.pythonPath, ctx);
    return found(python, ['-m', SERVER_MODULE, STDIO_FLAG], 'pythonPath', input, 'from the setting gddl.server.pythonPath');
  }

  const searched: string[] = [];
  const p = pathApi(input.platform);

  if (input.pythonExtensionInterpreter) {
    const dir = p.dirname(input.pythonExtensionInterpreter);
    const exe = findIn(dir, input, searched);
    if (exe) {
      return found(exe, [STDIO_FLAG], 'pythonExtension', input, `from the Python extension's interpreter ${input.pythonExtensionInterpreter}`);
    }
  }

  const venvFolders = input.searchWorkspaceVenv === false ? [] : input.workspaceFolders;
  for (const folder of venvFolders) {
    const exe = findIn(venvBinDir(p.join(folder, '.venv'), input.platform), input, searched);
    if (exe) return found(exe, [STDIO_FLAG], 'venv', input, `from the workspace virtual environment ${p.join(folder, '.venv')}`);
  }

  for (const dir of pathEntries(input)) {
    const exe = findIn(dir, input, searched);
    if (exe) return found(exe, [STDIO_FLAG], 'path', input, 'from PATH');
  }

  const where = input.pythonExtensionInterpreter
    ? `the Python extension's environment (${input.pythonExtensionInterpreter}), `
    : '';
  return {
    ok: false,
    searched,
    message:
      `The GDDL language server (${SERVER_EXECUTABLE}) was not found in ${where}` +
      `the workspace's .venv or on PATH. Install the GDDL tooling (pip install -e . in the project) ` +
      `or set gddl.server.command or gddl.server.pythonPath.`,
  };
}

/** The real-file-system check used by the extension. */
export function isExecutableFile(file: string): boolean {
  try {
    const st = fs.statSync(file);
    if (!st.isFile()) return false;
    if (process.platform === 'win32') return true;
    fs.accessSync(file, fs.constants.X_OK);
    return true;
  } catch {
    return false;
  }
}

/** A command line for display (quotes words with spaces). */
export function formatCommandLine(command: string, args: readonly string[]): string {
  return [command, ...args].map((w) => (/[\s"']/.test(w) || w === '' ? JSON.stringify(w) : w)).join(' ');
}
