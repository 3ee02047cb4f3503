// Bundles the extension (dist/extension.js) and the results panel's webview script
// (dist/webview.js: src/webview/main.ts with three.js, for the browser), or, with
// --tests, the unit tests (out/test/*.test.js).
//   node esbuild.mjs               development bundles with source maps
//   node esbuild.mjs --production  minified bundles (used by `vsce package`)
//   node esbuild.mjs --watch       rebuild on change
//   node esbuild.mjs --tests       bundle test/unit/*.test.ts for `node --test` (and the
//                                  webview script as out/webview/webview.js for its test)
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

/** The results panel's webview script: everything it needs in one file (no CDN, no network). */
const webviewBundle = {
  bundle: true,
  platform: 'browser',
  format: 'iife',
  target: 'es2020',
  logLevel: 'warning',
  entryPoints: ['src/webview/main.ts'],
  sourcesContent: false,
  legalComments: 'eof',
};

if (tests) {
  rmSync('out', { recursive: true, force: true });
  const entryPoints = readdirSync('test/unit')
    .filter((f) => f.endsWith('.test.ts'))
    .map((f) => `test/unit/${f}`);
  // `vscode` is the stand-in of test/stubs (only the activation test imports it);
  // jsdom (the webview test's browser) is loaded from node_modules.
  await Promise.all([
    esbuild.build({
      ...common,
      entryPoints,
      outdir: 'out/test',
      sourcemap: 'inline',
      alias: { vscode: './test/stubs/vscode-module.js' },
      external: ['jsdom'],
    }),
    // For test/unit/webview.test.ts, which runs it in jsdom.
    esbuild.build({ ...webviewBundle, outfile: 'out/webview/webview.js' }),
  ]);
} else {
  const extension = {
    ...common,
    entryPoints: ['src/extension.ts'],
    outfile: 'dist/extension.js',
    external: ['vscode'],
    minify: production,
    sourcemap: !production,
    sourcesContent: false,
  };
  const webview = { ...webviewBundle, outfile: 'dist/webview.js', minify: production, sourcemap: !production };
  if (watch) {
    for (const options of [extension, webview]) await (await esbuild.context(options)).watch();
  } else {
    rmSync('dist', { recursive: true, force: true });
    await Promise.all([esbuild.build(extension), esbuild.build(webview)]);
  }
}
