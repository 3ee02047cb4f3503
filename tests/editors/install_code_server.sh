#!/usr/bin/env bash
# Installs code-server 4.100.3 (VS Code 1.100.3, the last release that runs on Node 20)
# for the end-to-end test of the VS Code extension, into a cache folder outside the
# clone, and prints the path of its entry script. A second run finds it and returns at
# once. `npm install -g code-server` fails under npm 11 (nested install, ENOTEMPTY), and
# the packages' install scripts download binaries from GitHub, which CI cannot reach;
# so: npm pack, unpack, `npm install --omit=dev --ignore-scripts` in the three package
# folders, what postinstall.sh does by hand, `npm rebuild` of the native modules (argon2
# from source: libkrb5-dev and build-essential from apt), Debian's rg where
# @vscode/ripgrep expects its binary.
set -euo pipefail
VERSION=4.100.3
cache="${GDDL_EDITOR_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/gddl-editors}"
dest="$cache/code-server-$VERSION"
entry="$dest/out/node/entry.js"
if [ -f "$dest/.installed" ] && [ -f "$entry" ]; then
  echo "$entry"
  exit 0
fi
for tool in node npm rg cc make; do
  command -v "$tool" >/dev/null || { echo "install_code_server: $tool is missing" >&2; exit 1; }
done
node_major="$(node -p 'process.versions.node.split(".")[0]')"
if [ "$node_major" != 20 ]; then
  echo "install_code_server: code-server $VERSION needs Node 20, this is Node $node_major" >&2
  exit 1
fi
mkdir -p "$cache"
rm -rf "$dest" "$dest.tmp"
mkdir -p "$dest.tmp"
log="$cache/install-$VERSION.log"
set +e
(
  set -euo pipefail
  cd "$cache"
  [ -f "code-server-$VERSION.tgz" ] || npm pack "code-server@$VERSION" --silent
  tar xzf "$cache/code-server-$VERSION.tgz" -C "$dest.tmp" --strip-components=1
  cd "$dest.tmp"
  npm_flags=(--omit=dev --ignore-scripts --no-audit --no-fund --loglevel=error)
  npm install "${npm_flags[@]}"
  (cd lib/vscode && npm install "${npm_flags[@]}")
  (cd lib/vscode/extensions && npm install "${npm_flags[@]}")
  # postinstall.sh, without its npm install: the asar link and the helper scripts
  (cd lib/vscode && rm -rf node_modules.asar && ln -s node_modules node_modules.asar)
  (cd lib/vscode/bin/remote-cli && ln -sf code-linux.sh code-server)
  (cd lib/vscode/bin/helpers && ln -sf browser-linux.sh browser.sh)
  # native modules, built here (no prebuilt downloads); node-pty's post-install script
  # runs `npx node-gyp`, which needs a yes
  export npm_config_yes=true
  npm rebuild argon2 --build-from-source --loglevel=error
  (cd lib/vscode && npm rebuild @parcel/watcher @vscode/spdlog native-watchdog node-pty kerberos --loglevel=error)
  for built in node_modules/argon2/lib/binding/napi-v3/argon2.node lib/vscode/node_modules/node-pty/build/Release/pty.node \
      lib/vscode/node_modules/@vscode/spdlog/build/Release/spdlog.node lib/vscode/node_modules/kerberos/build/Release/kerberos.node \
      lib/vscode/node_modules/native-watchdog/build/Release/watchdog.node; do
    [ -f "$built" ] || { echo "not built: $built"; exit 1; }
  done
  # @vscode/ripgrep's install script downloads rg; use Debian's
  for rgdir in lib/vscode/node_modules/@vscode/ripgrep; do
    mkdir -p "$rgdir/bin" && ln -sf "$(command -v rg)" "$rgdir/bin/rg"
  done
) >"$log" 2>&1
rc=$?
set -e
if [ "$rc" != 0 ]; then
  echo "install_code_server: failed, see $log" >&2
  tail -n 20 "$log" >&2
  exit 1
fi
mv "$dest.tmp" "$dest"
touch "$dest/.installed"
echo "$entry"
