#!/usr/bin/env node
// Developer aid: print the TextMate scopes of every token of a .gddl file.
//   node scripts/dump-tokens.mjs file.gddl
// Uses vscode-textmate and vscode-oniguruma (installed with vscode-tmgrammar-test).
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const require = createRequire(import.meta.url);
const vsctm = require('vscode-textmate');
const oniguruma = require('vscode-oniguruma');
const root = join(dirname(fileURLToPath(import.meta.url)), '..');

const wasm = readFileSync(join(dirname(require.resolve('vscode-oniguruma')), 'onig.wasm')).buffer;
await oniguruma.loadWASM(wasm);
const registry = new vsctm.Registry({
  onigLib: Promise.resolve({
    createOnigScanner: (p) => new oniguruma.OnigScanner(p),
    createOnigString: (s) => new oniguruma.OnigString(s),
  }),
  loadGrammar: async () =>
    vsctm.parseRawGrammar(readFileSync(join(root, 'syntaxes/gddl.tmLanguage.json'), 'utf8'), 'gddl.json'),
});
const grammar = await registry.loadGrammar('source.gddl');
let stack = vsctm.INITIAL;
readFileSync(process.argv[2], 'utf8').split(/\r?\n/).forEach((line, n) => {
  const r = grammar.tokenizeLine(line, stack);
  stack = r.ruleStack;
  console.log(`${n + 1}: ${line}`);
  for (const t of r.tokens) {
    const text = line.slice(t.startIndex, t.endIndex);
    if (!text.trim()) continue;
    console.log(`    ${JSON.stringify(text).padEnd(32)} ${t.scopes.slice(1).join(' ')}`);
  }
});
