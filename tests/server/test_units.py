"""Unit tests of the server's pure parts: position conversion and settings."""
from __future__ import annotations

import pytest
from lsprotocol import types as lsp

from server.positions import UTF8, UTF16, UTF32, Positions, column_to_units, units_to_column
from server.settings import Settings, from_options, parse_options

LINE = 'a: "ü😀✓" b'      # ü: 1 UTF-16 unit / 2 bytes; 😀: 2 units / 4 bytes; ✓: 1 unit / 3 bytes


@pytest.mark.parametrize("encoding, expected", [(UTF32, 7), (UTF16, 8), (UTF8, 13)])
def test_column_of_b_in_each_encoding(encoding, expected):
    col = LINE.index("b") - 2        # the closing quote
    assert column_to_units(LINE, col, encoding) == expected
    assert units_to_column(LINE, expected, encoding) == col


def test_inside_a_surrogate_pair_moves_to_the_character_start():
    emoji = LINE.index("😀")
    assert units_to_column(LINE, column_to_units(LINE, emoji, UTF16) + 1, UTF16) == emoji


def test_positions_round_trip_every_offset():
    text = "x: 1 cm\n" + LINE + "\n\n// ✓ end"
    for encoding in (UTF8, UTF16, UTF32):
        pos = Positions(text, encoding)
        for offset in range(len(text) + 1):
            assert pos.offset(pos.position(offset)) == offset


def test_positions_clamp_past_the_end():
    pos = Positions("ab\ncd", UTF16)
    assert pos.offset(lsp.Position(line=9, character=0)) == 5
    assert pos.offset(lsp.Position(line=0, character=99)) == 2


def test_settings_from_client_options():
    s = from_options({"diagnostics": {"debounceMs": 10}, "plan": {"samples": "50", "seed": 4},
                      "exclude": ["**/build/**"]})
    assert s == Settings(debounce_ms=10, samples=50, seed=4, exclude=("**/build/**",))
    assert from_options({"plan": {"samples": "many"}, "diagnostics": "fast"}) == Settings()
    assert from_options(None, s) == s
    assert from_options({"diagnostics": {"debounceMs": -5}}).debounce_ms == 0


@pytest.mark.parametrize("options,field,expected", [
    ({"diagnostics": {"debounceMs": 1e999}}, "debounce_ms", 300),          # infinite (json: 1e999)
    ({"diagnostics": {"debounceMs": float("nan")}}, "debounce_ms", 300),
    ({"diagnostics": {"debounceMs": 2.5}}, "debounce_ms", 300),
    ({"diagnostics": {"debounceMs": 10**30}}, "debounce_ms", 10_000),
    ({"plan": {"samples": 10**12}}, "samples", 100_000),
    ({"plan": {"samples": True}}, "samples", 200),
    ({"plan": {"seed": [1]}}, "seed", 0),
    ({"plan": {"showReport": "yes"}}, "show_report", True),
    ({"exclude": "**/x/**"}, "exclude", ("**/node_modules/**", "**/.*/**")),
    ({"exclude": [3]}, "exclude", ("**/node_modules/**", "**/.*/**")),
])
def test_every_setting_is_validated_with_a_warning(options, field, expected):
    base = Settings(debounce_ms=50, samples=7, seed=3, exclude=("a",), show_report=False)
    settings, warnings = parse_options(options, base)
    assert getattr(settings, field) == expected and len(warnings) == 1, warnings
    assert options and all("gddl." in w for w in warnings)


def test_vscode_extension_declares_the_servers_custom_token_types():
    import json

    from gddl_lang.ide.tokens import TOKEN_TYPES
    from tests.conftest import ROOT
    standard = {"namespace", "class", "enum", "interface", "struct", "typeParameter", "type", "parameter",
                "variable", "property", "enumMember", "decorator", "event", "function", "method", "macro",
                "label", "comment", "string", "keyword", "number", "regexp", "operator"}
    manifest = json.loads((ROOT / "vscode-extension" / "package.json").read_text())
    declared = {t["id"] for t in manifest["contributes"]["semanticTokenTypes"]}
    assert set(TOKEN_TYPES) - standard == declared
    scoped = set(manifest["contributes"]["semanticTokenScopes"][0]["scopes"])
    assert declared == scoped
