"""Completion (also while the text is broken), quick fixes and inlay hints, end to end."""
from __future__ import annotations

import pytest
from lsprotocol import types as lsp

from .conftest import open_doc, position_of, replace_all, wait_for_diagnostics

pytestmark = pytest.mark.asyncio(loop_scope="module")


def labels(result) -> list[str]:
    items = result.items if isinstance(result, lsp.CompletionList) else result
    return [i.label for i in items]


async def complete(client, uri, text, marker, delta):
    return await client.text_document_completion_async(lsp.CompletionParams(
        text_document=lsp.TextDocumentIdentifier(uri=uri), position=position_of(text, marker, delta)))


async def test_completion_offers_the_objects_robot_links(client, workspace_dir):
    path = workspace_dir / "spray_bottle" / "object.gddl"
    text = path.read_text()
    uri = open_doc(client, path, text)
    result = await complete(client, uri, text, "link: spray_bottle.trigger_link", len("link: spray_bottle."))
    found = labels(result)
    assert {"base_link", "trigger_link", "head_link"} <= set(found) or \
        {"spray_bottle.base_link", "spray_bottle.trigger_link"} <= set(found), found[:10]
    assert not any("sdh" in f for f in found), "only the object's own robot"
    client.text_document_did_close(lsp.DidCloseTextDocumentParams(text_document=lsp.TextDocumentIdentifier(uri=uri)))


async def test_completion_while_the_text_is_broken(client, workspace_dir):
    path = workspace_dir / "spray_bottle" / "object.gddl"
    text = path.read_text()
    uri = open_doc(client, path, text, version=1)
    await wait_for_diagnostics(client, uri)
    # the user is typing a new region: the line after `link:` is half written
    marker = "BottleTriggerRegion: RealRegion {\n  origin: {bottle_trigger}\n  link: "
    broken = text.replace(marker + "spray_bottle.trigger_link\n", marker + "spray_bottle.\n", 1)
    assert broken != text
    replace_all(client, uri, broken, version=2)
    await wait_for_diagnostics(client, uri, lambda ds: any(d.code == "syntax-error" for d in ds) or True)
    result = await complete(client, uri, broken, marker + "spray_bottle.", len(marker + "spray_bottle."))
    assert any(lbl.endswith("trigger_link") for lbl in labels(result)), labels(result)[:10]
    replace_all(client, uri, text, version=3)
    client.text_document_did_close(lsp.DidCloseTextDocumentParams(text_document=lsp.TextDocumentIdentifier(uri=uri)))


async def test_units_after_a_number_ranked_by_dimension(client, workspace_dir):
    path = workspace_dir / "spray_bottle" / "geometry.gddl"
    text = path.read_text()
    uri = open_doc(client, path, text)
    result = await complete(client, uri, text, "PositionVector(8 cm", len("PositionVector(8 "))
    items = sorted(result.items, key=lambda i: i.sort_text or i.label)
    top = [i.label for i in items[:8]]
    assert "cm" in top and "m" in top, top
    assert "N" not in top and "rad" not in top, top
    client.text_document_did_close(lsp.DidCloseTextDocumentParams(text_document=lsp.TextDocumentIdentifier(uri=uri)))


async def test_declaration_snippets_at_top_level(client, workspace_dir):
    path = workspace_dir / "spray_bottle" / "affordances.gddl"
    text = path.read_text() + "\n"
    uri = open_doc(client, path, text)
    end = lsp.Position(line=text.count("\n"), character=0)
    result = await client.text_document_completion_async(lsp.CompletionParams(
        text_document=lsp.TextDocumentIdentifier(uri=uri), position=end))
    snippets = [i for i in result.items if i.insert_text_format == lsp.InsertTextFormat.Snippet]
    assert any("Object" in i.label for i in snippets) and any("GraspSpecification" in i.label for i in snippets)
    client.text_document_did_close(lsp.DidCloseTextDocumentParams(text_document=lsp.TextDocumentIdentifier(uri=uri)))


async def test_did_you_mean_quick_fix_repairs_the_reference(client, workspace_dir):
    path = workspace_dir / "spray_bottle" / "object.gddl"
    text = path.read_text()
    typo = text.replace("offered_affordances: [transport_affordance", "offered_affordances: [transport_afordance", 1)
    uri = open_doc(client, path, typo, version=1)
    diags = await wait_for_diagnostics(client, uri, lambda ds: any(d.code == "unresolved-reference" for d in ds))
    d = next(d for d in diags if d.code == "unresolved-reference")
    actions = await client.text_document_code_action_async(lsp.CodeActionParams(
        text_document=lsp.TextDocumentIdentifier(uri=uri), range=d.range,
        context=lsp.CodeActionContext(diagnostics=[d])))
    fix = next(a for a in actions if isinstance(a, lsp.CodeAction) and "transport_affordance" in a.title)
    assert fix.kind == lsp.CodeActionKind.QuickFix
    (edits,) = fix.edit.changes.values()
    fixed = apply(typo, edits)
    assert fixed == text
    replace_all(client, uri, fixed, version=2)
    await wait_for_diagnostics(client, uri, lambda ds: not ds)
    client.text_document_did_close(lsp.DidCloseTextDocumentParams(text_document=lsp.TextDocumentIdentifier(uri=uri)))


def apply(text: str, edits) -> str:
    lines = text.split("\n")
    offsets = [0]
    for ln in lines:
        offsets.append(offsets[-1] + len(ln) + 1)

    def off(p):  # ASCII text here: UTF-16 units are code points
        return offsets[p.line] + p.character
    for e in sorted(edits, key=lambda e: off(e.range.start), reverse=True):
        text = text[:off(e.range.start)] + e.new_text + text[off(e.range.end):]
    return text


async def test_inlay_hints_show_si_values_of_non_si_quantities(client, workspace_dir):
    path = workspace_dir / "spray_bottle" / "task.gddl"
    text = path.read_text()
    end = lsp.Position(line=text.count("\n") + 1, character=0)
    hints = await client.text_document_inlay_hint_async(lsp.InlayHintParams(
        text_document=lsp.TextDocumentIdentifier(uri=path.as_uri()),
        range=lsp.Range(start=lsp.Position(line=0, character=0), end=end)))
    at = position_of(text, "10 cm.s^-1", len("10 cm.s^-1"))
    labels_at = [h.label for h in hints if h.position == at]
    assert labels_at and "0.1 m/s" in str(labels_at[0]), [(h.position, h.label) for h in hints][:5]
    si = position_of(text, "0 m.s^-1", len("0 m.s^-1"))
    assert not [h for h in hints if h.position == si], "no hint on a quantity already in SI"


async def test_completion_of_a_strategy_task_and_of_regions_in_region_usage(client, workspace_dir):
    proto = workspace_dir / "spray_bottle" / "prototype.gddl"
    text = proto.read_text()
    uri = open_doc(client, proto, text)
    result = await complete(client, uri, text, "task: spray_task.carry", len("task: spray_task."))
    assert {"carry", "spray"} <= {lbl.rsplit(".", 1)[-1] for lbl in labels(result)}, labels(result)[:10]
    client.text_document_did_close(lsp.DidCloseTextDocumentParams(text_document=lsp.TextDocumentIdentifier(uri=uri)))
    task = workspace_dir / "spray_bottle" / "task.gddl"
    text = task.read_text()
    uri = open_doc(client, task, text)
    result = await complete(client, uri, text, "          BottleTriggerRegion: Required", len("          "))
    found = set(labels(result))
    assert {"BottleSprayConeRegion", "BottleTriggerRegion", "BottleHandleRegion"} <= found, sorted(found)[:10]
    client.text_document_did_close(lsp.DidCloseTextDocumentParams(text_document=lsp.TextDocumentIdentifier(uri=uri)))
