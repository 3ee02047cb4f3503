/**
 * Result files on disk: reading one into a checked PlanResult, and listing those in
 * the workspace's `.gddl/results/` folders (newest first) for *GDDL: Show Plan Result*.
 *
 * No `vscode` import; the file system is injected so tests can fake it.
 */

import { promises as fsp } from 'node:fs';
import { basename, join } from 'node:path';

import { parsePlanResultText, PlanResult, ResultError } from './resultModel';

export const RESULTS_FOLDER = join('.gddl', 'results');

export interface ResultFileSystem {
  readFile(path: string): Promise<string>;
  readdir(path: string): Promise<string[]>;
  stat(path: string): Promise<{ mtimeMs: number; isFile(): boolean }>;
}

export const nodeFileSystem: ResultFileSystem = {
  readFile: (p) => fsp.readFile(p, 'utf8'),
  readdir: (p) => fsp.readdir(p),
  stat: (p) => fsp.stat(p),
};

/** Reads and checks a result file; the error says which file and what is wrong. */
export async function loadPlanFile(path: string, fs: Pick<ResultFileSystem, 'readFile'> = nodeFileSystem): Promise<PlanResult> {
  let text: string;
  try {
    text = await fs.readFile(path);
  } catch (err) {
    const reason = err instanceof Error ? err.message : String(err);
    throw new ResultError(`cannot read the plan result: ${reason}`, path);
  }
  try {
    return parsePlanResultText(text);
  } catch (err) {
    throw new ResultError(err instanceof Error ? err.message : String(err), basename(path));
  }
}

export interface ResultFileEntry {
  path: string;
  name: string;
  /** The workspace folder it belongs to. */
  folder: string;
  mtimeMs: number;
}

/** The `*.json` files of `<folder>/.gddl/results/` of every folder, newest first. */
export async function listResultFiles(folders: readonly string[], fs: ResultFileSystem = nodeFileSystem): Promise<ResultFileEntry[]> {
  const entries: ResultFileEntry[] = [];
  for (const folder of folders) {
    const dir = join(folder, RESULTS_FOLDER);
    let names: string[];
    try {
      names = await fs.readdir(dir);
    } catch {
      continue;
    }
    for (const name of names.filter((n) => n.toLowerCase().endsWith('.json'))) {
      const path = join(dir, name);
      try {
        const st = await fs.stat(path);
        if (st.isFile()) entries.push({ path, name, folder, mtimeMs: st.mtimeMs });
      } catch {
        // vanished in between
      }
    }
  }
  return entries.sort((a, b) => b.mtimeMs - a.mtimeMs || a.path.localeCompare(b.path));
}
