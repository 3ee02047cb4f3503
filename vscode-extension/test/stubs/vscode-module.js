// What `require('vscode')` returns in the test bundle: the stand-in of vscode.ts, with
// every name it does not define answered by a universal no-op (vscode-languageclient
// reads many enums and classes that these tests never exercise).
'use strict';
const stub = require('./vscode.ts');

const cache = {};
module.exports = new Proxy(stub, {
  get(target, key) {
    if (key in target) return target[key];
    if (key === '__esModule' || key === 'default' || typeof key === 'symbol') return undefined;
    return (cache[key] ??= stub.universal());
  },
});
