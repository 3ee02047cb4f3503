// Bundles the extension (dist/extension.js) or, with --tests, the unit tests (out/test/*.test.js).
//   node esbuild.mjs               development bundle with source map
//   node esbuild.mjs --production  minified bundle (used by `vsce package`)
//   node esbuild.mjs --watch       rebuild on change
//   node esbuild.mjs --tests       bundle test/unit/*.test.ts for `node --test`
import * as esbuild from 'esbuild';
import { readdirSync, rmSync } from 'node:fs';

const production = process.argv.includes('--production');
const watch = process.argv.includes('--watch');
const tests = process.argv.includes('--tests');

/** @type {import('esbuild').BuildOptions} */
const common = {
  bundle: true,
  platform: 'node',
  format: 'cjs',
  target: 'node18',
  logLevel: 'warning',
};

if (tests) {
  rmSync('out', { recursive: true, force: true });
  const entryPoints = readdirSync('test/unit')
    .filter((f) => f.endsWith('.test.ts'))
    .map((f) => `test/unit/${f}`);
  // `vscode` is the stand-in of test/stubs (only the activation test imports it).
  await esbuild.build({
    ...common,
    entryPoints,
    outdir: 'out/test',
    sourcemap: 'inline',
    alias: { vscode: './test/stubs/vscode-module.js' },
  });
} else {
  const options = {
    ...common,
    entryPoints: ['src/extension.ts'],
    outfile: 'dist/extension.js',
    external: ['vscode'],
    minify: production,
    sourcemap: !production,
    sourcesContent: false,
  };
  if (watch) {
    const ctx = await esbuild.context(options);
    await ctx.watch();
  } else {
    rmSync('dist', { recursive: true, force: true });
    await esbuild.build(options);
  }
}
