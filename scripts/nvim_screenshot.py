"""Writes docs/images/neovim.png: Neovim editing the spray bottle with the real gddl-lsp.

    .venv/bin/python scripts/nvim_screenshot.py [-o OUT.png] [--timeout SECONDS]

Headless: Neovim runs in a private tmux server of a fixed size on a copy of
examples/spray_bottle + examples/hands (with a `.git` root marker), configured by a
minimal init that puts editors/vim on 'runtimepath' and calls
`require('gddl.lsp').setup()` with the project's `.venv/bin/gddl-lsp`. The top window
shows prototype.gddl with the example's deliberate error (sign and virtual text), the
bottom one object.gddl with the omni-completion menu after `link: spray_bottle.`. The
pane is captured with its escape sequences (`tmux capture-pane -e`) and drawn cell by
cell with DejaVu Sans Mono (Pillow). Needs nvim (0.7+), tmux and Pillow; prints the PNG's
path, exits 1 with the last screen on stderr when a step times out. Everything it
starts (the tmux server, Neovim, the server) and its temporary folder are removed on exit.
"""
from __future__ import annotations

import argparse
import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unicodedata
from pathlib import Path

from PIL import Image, ImageDraw, ImageFont

REPO = Path(__file__).resolve().parent.parent
DEFAULT_OUT = REPO / "docs" / "images" / "neovim.png"
FONT_DIR = Path("/usr/share/fonts/truetype/dejavu")
COLS, ROWS = 120, 36

# ---------------------------------------------------------------- terminal colours

DEFAULT_FG = (0xD0, 0xD0, 0xD0)
DEFAULT_BG = (0x1C, 0x1C, 0x1C)
# Colours 0-15: a Tango-like set (legible on the dark background); 16-255: xterm's.
BASE16 = [
    (0x2E, 0x34, 0x36), (0xEF, 0x4B, 0x4B), (0x73, 0xC9, 0x36), (0xE0, 0xC0, 0x40),
    (0x52, 0x8B, 0xD8), (0xB5, 0x7E, 0xDC), (0x3F, 0xC1, 0xC9), (0xD3, 0xD7, 0xCF),
    (0x75, 0x7B, 0x78), (0xFF, 0x6E, 0x6E), (0x9A, 0xE5, 0x5A), (0xFC, 0xE9, 0x4F),
    (0x82, 0xAF, 0xEF), (0xD7, 0x9C, 0xE8), (0x6E, 0xE0, 0xE6), (0xF4, 0xF4, 0xF0),
]


def palette256() -> list[tuple[int, int, int]]:
    colours = list(BASE16)
    steps = [0, 95, 135, 175, 215, 255]
    colours += [(steps[r], steps[g], steps[b]) for r in range(6) for g in range(6) for b in range(6)]
    colours += [(8 + 10 * i,) * 3 for i in range(24)]
    return colours


PALETTE = palette256()

# ---------------------------------------------------------------- ANSI -> cells

SGR = re.compile(r"\x1b\[([0-9;:]*)m")
OTHER_ESCAPE = re.compile(r"\x1b(\[[0-9;:?]*[A-Za-z]|\][^\x07\x1b]*(\x07|\x1b\\)|[()][A-Za-z0-9]|.)")


class Style:
    __slots__ = ("fg", "bg", "bold", "italic", "underline", "reverse", "dim")

    def __init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        self.fg = self.bg = None
        self.bold = self.italic = self.underline = self.reverse = self.dim = False

    def copy(self) -> "Style":
        s = Style()
        for name in self.__slots__:
            setattr(s, name, getattr(self, name))
        return s

    def apply(self, params: str) -> None:
        codes = [p.split(":") for p in params.split(";")] if params else [["0"]]
        i = 0
        while i < len(codes):
            head = codes[i]
            n = int(head[0]) if head[0].isdigit() else 0
            if n in (38, 48) and len(head) > 1:  # colon form 38:5:n / 38:2::r:g:b
                rest = [int(x) for x in head[1:] if x.isdigit()]
                colour = PALETTE[rest[1]] if rest and rest[0] == 5 and len(rest) > 1 else (
                    tuple(rest[-3:]) if rest and rest[0] == 2 and len(rest) >= 4 else None)
                setattr(self, "fg" if n == 38 else "bg", colour)
            elif n in (38, 48):
                mode = codes[i + 1][0] if i + 1 < len(codes) else ""
                colour = None
                if mode == "5" and i + 2 < len(codes):
                    colour = PALETTE[int(codes[i + 2][0]) % 256]
                    i += 2
                elif mode == "2" and i + 4 < len(codes):
                    colour = tuple(int(codes[i + k][0] or 0) for k in (2, 3, 4))
                    i += 4
                setattr(self, "fg" if n == 38 else "bg", colour)
            elif n == 0:
                self.reset()
            elif n == 1:
                self.bold = True
            elif n == 2:
                self.dim = True
            elif n == 3:
                self.italic = True
            elif n == 4:
                self.underline = len(head) < 2 or head[1] != "0"
            elif n == 7:
                self.reverse = True
            elif n == 22:
                self.bold = self.dim = False
            elif n == 23:
                self.italic = False
            elif n == 24:
                self.underline = False
            elif n == 27:
                self.reverse = False
            elif 30 <= n <= 37:
                self.fg = PALETTE[n - 30]
            elif n == 39:
                self.fg = None
            elif 40 <= n <= 47:
                self.bg = PALETTE[n - 40]
            elif n == 49:
                self.bg = None
            elif 90 <= n <= 97:
                self.fg = PALETTE[n - 90 + 8]
            elif 100 <= n <= 107:
                self.bg = PALETTE[n - 100 + 8]
            i += 1


def char_width(ch: str) -> int:
    if unicodedata.combining(ch):
        return 0
    return 2 if unicodedata.east_asian_width(ch) in ("W", "F") else 1


def parse_screen(text: str, cols: int, rows: int) -> list[list[tuple[str, Style]]]:
    """The grid of (character, style) cells of `tmux capture-pane -e -p` output."""
    blank = Style()
    grid = [[(" ", blank) for _ in range(cols)] for _ in range(rows)]
    style = Style()  # capture-pane carries attributes over line ends
    for y, line in enumerate(text.split("\n")[:rows]):
        x, pos = 0, 0
        while pos < len(line):
            if line[pos] == "\x1b":
                m = SGR.match(line, pos)
                if m:
                    style.apply(m.group(1))
                    pos = m.end()
                    continue
                m = OTHER_ESCAPE.match(line, pos)
                pos = m.end() if m else pos + 1
                continue
            ch = line[pos]
            pos += 1
            w = char_width(ch)
            if w == 0 or ch in "\r":
                continue
            if x < cols:
                grid[y][x] = (ch, style.copy())
                if w == 2 and x + 1 < cols:
                    grid[y][x + 1] = ("", style.copy())
            x += w
    return grid


def render(grid, out: Path, cursor: tuple[int, int] | None, font_size: int = 16) -> None:
    regular = ImageFont.truetype(str(FONT_DIR / "DejaVuSansMono.ttf"), font_size)
    fonts = {
        (False, False): regular,
        (True, False): ImageFont.truetype(str(FONT_DIR / "DejaVuSansMono-Bold.ttf"), font_size),
        (False, True): ImageFont.truetype(str(FONT_DIR / "DejaVuSansMono-Oblique.ttf"), font_size),
        (True, True): ImageFont.truetype(str(FONT_DIR / "DejaVuSansMono-BoldOblique.ttf"), font_size),
    }
    ascent, descent = regular.getmetrics()
    cw = round(regular.getlength("M"))
    ch_ = ascent + descent + 2
    pad = 12
    rows, cols = len(grid), len(grid[0])
    img = Image.new("RGB", (cols * cw + 2 * pad, rows * ch_ + 2 * pad), DEFAULT_BG)
    draw = ImageDraw.Draw(img)
    for y, row in enumerate(grid):
        for x, (char, st) in enumerate(row):
            fg = st.fg or DEFAULT_FG
            bg = st.bg or DEFAULT_BG
            if st.reverse:
                fg, bg = (st.bg or DEFAULT_BG), (st.fg or DEFAULT_FG)
            if st.dim:
                fg = tuple((a + b) // 2 for a, b in zip(fg, bg))
            px, py = pad + x * cw, pad + y * ch_
            wide = x + 1 < cols and row[x + 1][0] == ""
            if bg != DEFAULT_BG:
                draw.rectangle([px, py, px + cw * (2 if wide else 1) - 1, py + ch_ - 1], fill=bg)
            if char and char != " ":
                if char in "│┃":  # a continuous vertical separator
                    draw.line([px + cw // 2, py, px + cw // 2, py + ch_ - 1], fill=fg)
                else:
                    draw.text((px, py + 1 + ascent), char, font=fonts[(st.bold, st.italic)],
                              fill=fg, anchor="ls")
            if st.underline:
                draw.line([px, py + ch_ - 2, px + cw - 1, py + ch_ - 2], fill=fg)
    if cursor is not None:  # insert mode: a bar cursor
        cx, cy = cursor
        px, py = pad + cx * cw, pad + cy * ch_
        draw.rectangle([px, py + 1, px + 1, py + ch_ - 2], fill=DEFAULT_FG)
    out.parent.mkdir(parents=True, exist_ok=True)
    img.save(out, optimize=True)


# ---------------------------------------------------------------- driving Neovim

INIT_LUA = r"""
vim.opt.runtimepath:prepend(%(vim_dir)s)
vim.cmd('filetype plugin indent on')
vim.cmd('syntax on')
vim.o.background = 'dark'
vim.o.termguicolors = false
vim.o.number = true
vim.o.signcolumn = 'yes'
vim.o.laststatus = 2
vim.o.showmode = true
vim.o.splitbelow = true
vim.o.completeopt = 'menuone,noinsert'
vim.o.pumheight = 8
vim.o.shortmess = vim.o.shortmess .. 'I'
vim.o.swapfile = false
-- The default colour scheme, with a legible completion menu and quieter gutters.
vim.cmd([[
  highlight Pmenu ctermfg=252 ctermbg=238
  highlight PmenuSel ctermfg=255 ctermbg=25 cterm=bold
  highlight PmenuSbar ctermbg=240
  highlight PmenuThumb ctermbg=250
  highlight SignColumn ctermbg=NONE
  highlight LineNr ctermfg=243
  highlight StatusLine cterm=bold ctermfg=255 ctermbg=239
  highlight StatusLineNC cterm=NONE ctermfg=250 ctermbg=237
]])

function _G.gddl_lsp_status()
  local clients = vim.lsp.get_clients and vim.lsp.get_clients({ bufnr = 0 })
    or vim.tbl_values(vim.lsp.buf_get_clients(0))
  for _, c in ipairs(clients) do
    if c.name == 'gddl' then
      return 'gddl-lsp '
    end
  end
  return ''
end
vim.o.statusline = ' %%f %%m%%r%%=%%{v:lua.gddl_lsp_status()}  %%l:%%c  %%P '

-- Neovim 0.7 does not set 'omnifunc' for language-server buffers (0.10+ does).
vim.api.nvim_create_autocmd('FileType', {
  pattern = 'gddl',
  callback = function(args)
    vim.bo[args.buf].omnifunc = 'v:lua.vim.lsp.omnifunc'
  end,
})

require('gddl.lsp').setup({ cmd = { %(server)s, '--stdio' } })
"""

TMUX_CONF = """\
set -g default-terminal "xterm-256color"
set -g status off
set -sg escape-time 10
set -g history-limit 100
"""


class Timeout(Exception):
    pass


class Tmux:
    def __init__(self, socket: Path, conf: Path) -> None:
        self.base = ["tmux", "-S", str(socket), "-f", str(conf)]

    def run(self, *args: str, check: bool = True) -> str:
        r = subprocess.run([*self.base, *args], capture_output=True, text=True, timeout=15)
        if check and r.returncode != 0:
            raise RuntimeError(f"tmux {' '.join(args)}: {r.stderr.strip()}")
        return r.stdout

    def keys(self, *keys: str, literal: bool = False, pause: float = 0.25) -> None:
        self.run("send-keys", "-t", "shot", *(["-l"] if literal else []), *keys)
        time.sleep(pause)

    def type(self, text: str) -> None:
        self.keys(text, literal=True)

    def screen(self, escapes: bool = False) -> str:
        return self.run("capture-pane", "-t", "shot", "-p", *(["-e", "-N"] if escapes else []))

    def wait_for(self, what: str, test, deadline: float, poll: float = 0.25) -> str:
        while True:
            text = self.screen()
            if test(text):
                return text
            if time.monotonic() > deadline:
                raise Timeout(f"timed out waiting for {what}; last screen:\n{text}")
            time.sleep(poll)


def lua_string(s: str) -> str:
    return "'" + s.replace("\\", "\\\\").replace("'", "\\'") + "'"


def take(out: Path, server: str, timeout: float) -> Path:
    deadline = time.monotonic() + timeout
    tmp = Path(tempfile.mkdtemp(prefix="gddl-nvim-shot-"))
    tmux = Tmux(tmp / "tmux.sock", tmp / "tmux.conf")  # a private server, not the user's
    nvim_pid = None
    try:
        ws = tmp / "ws"
        ws.mkdir()
        for name in ("spray_bottle", "hands"):
            shutil.copytree(REPO / "examples" / name, ws / name)
        (ws / ".git").mkdir()  # the root marker: the workspace is the copy
        (tmp / "tmux.conf").write_text(TMUX_CONF)
        init = tmp / "init.lua"
        init.write_text(INIT_LUA % {"vim_dir": lua_string(str(REPO / "editors" / "vim")),
                                    "server": lua_string(server)})
        xdg = {k: str(tmp / "xdg" / k.lower()) for k in
               ("XDG_CONFIG_HOME", "XDG_DATA_HOME", "XDG_STATE_HOME", "XDG_CACHE_HOME")}
        command = shlex.join(["env", "TERM=xterm-256color", *(f"{k}={v}" for k, v in xdg.items()),
                              "nvim", "-u", str(init), "-i", "NONE", "-n",
                              "spray_bottle/prototype.gddl"])
        tmux.run("new-session", "-d", "-s", "shot", "-x", str(COLS), "-y", str(ROWS),
                 "-c", str(ws), command)
        nvim_pid = int(tmux.run("display-message", "-p", "-t", "shot", "#{pane_pid}"))

        # 1. The deliberate error on the gripper specification: sign and virtual text.
        tmux.wait_for("Neovim", lambda s: "GraspPrototype" in s, deadline)
        tmux.type(":39")
        tmux.keys("Enter")
        tmux.wait_for("the diagnostic", lambda s: "cannot perform" in s, deadline)

        # 2. object.gddl below, completion after `link: spray_bottle.` (its line 14).
        tmux.type(":split spray_bottle/object.gddl")
        tmux.keys("Enter", pause=0.5)
        tmux.wait_for("object.gddl and the server attached",
                      lambda s: "BottleTriggerRegion" in s and s.count("gddl-lsp") >= 2, deadline)
        # The top window ends with the whole gripper specification (lines 39-42).
        tmux.type(":wincmd k | 42 | execute 'normal! zb' | 39 | wincmd j")
        tmux.keys("Enter")
        tmux.type(":6")
        tmux.keys("Enter")
        tmux.keys("z", "t")
        tmux.type(":14")
        tmux.keys("Enter")
        tmux.keys("f", ".", "l", "d", "$")  # `link: spray_bottle.` with the cursor after the dot
        tmux.keys("a")

        def menu_shown(s: str) -> bool:
            return "trigger_link" in s and "base_link" in s.split("BottleTriggerRegion", 1)[-1]

        for attempt in range(3):
            tmux.keys("C-x", "C-o", pause=0.5)
            try:
                tmux.wait_for("the completion menu", menu_shown,
                              min(deadline, time.monotonic() + 15))
                break
            except Timeout:
                if attempt == 2 or time.monotonic() > deadline:
                    raise
                tmux.keys("Escape", "a")  # leave the failed completion, try again
        time.sleep(0.5)  # let the menu finish drawing

        text = tmux.screen(escapes=True)
        x, y = (int(v) for v in tmux.run("display-message", "-p", "-t", "shot",
                                         "#{cursor_x} #{cursor_y}").split())
        render(parse_screen(text, COLS, ROWS), out, (x, y))
        return out
    finally:
        tmux.run("kill-server", check=False)  # Neovim gets SIGHUP and stops the server
        stop(nvim_pid)
        shutil.rmtree(tmp, ignore_errors=True)


def stop(pid: int | None, wait: float = 5.0) -> None:
    """Waits for the process `pid` to exit; kills it when it does not."""
    if pid is None:
        return
    end = time.monotonic() + wait
    while time.monotonic() < end:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return
        time.sleep(0.1)
    try:
        os.kill(pid, signal.SIGKILL)
    except ProcessLookupError:
        pass


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", type=Path, default=DEFAULT_OUT)
    ap.add_argument("--server", default=str(REPO / ".venv" / "bin" / "gddl-lsp"),
                    help="the gddl-lsp executable (default: .venv/bin/gddl-lsp)")
    ap.add_argument("--timeout", type=float, default=120.0, help="seconds for the whole run")
    args = ap.parse_args(argv)
    for tool in ("tmux", "nvim"):
        if not shutil.which(tool):
            print(f"nvim_screenshot: {tool} is not installed", file=sys.stderr)
            return 1
    if not (FONT_DIR / "DejaVuSansMono.ttf").is_file():
        print(f"nvim_screenshot: DejaVu Sans Mono is not in {FONT_DIR} (fonts-dejavu-core)", file=sys.stderr)
        return 1
    if not os.access(args.server, os.X_OK):
        print(f"nvim_screenshot: no language server at {args.server}", file=sys.stderr)
        return 1
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(1))  # still clean up
    try:
        out = take(args.output.resolve(), args.server, args.timeout)
    except (Timeout, RuntimeError, subprocess.TimeoutExpired) as e:
        print(f"nvim_screenshot: {e}", file=sys.stderr)
        return 1
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
