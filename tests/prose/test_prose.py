"""No run result is typed into prose: notebook markdown, the README and the docs state numbers only as inputs."""

from __future__ import annotations

import re

import yaml

from tests.prose.scan import ROOT, allowed_inputs, input_numbers, prose_blocks, scan


def test_no_run_result_is_typed_into_prose():
    hits = scan(prose_blocks(), input_numbers(), allowed_inputs())
    assert not hits, "run results typed into prose (state them through code, or list a true input in " + (
        "tests/prose/inputs.yaml):\n" + "\n".join(f"  {h.file} ({h.where}): {h.text!r}" for h in hits)
    )


def test_the_scan_finds_a_typed_result_and_spares_inputs():
    nums = input_numbers()
    blocks = [
        ("notebooks/x.ipynb", "cell 1", "The knee RMSE was 8.37 deg on stairs, and accuracy 97 to 98.3 %."),
        (
            "notebooks/x.ipynb",
            "cell 2",
            "The suit samples at 60 Hz; the dissertation reports 0.11 m (`0.1234 m` is code).",
        ),
        ("docs/y.md", "text", "<!-- prose-inputs: sources -->EuRoC: 6.123 cm<!-- /prose-inputs -->"),
    ]
    hits = scan(blocks, nums, {})
    assert [h.text for h in hits] == ["8.37 deg", "97 to 98.3 %"]
    assert scan(blocks[:1], nums, {"notebooks/x.ipynb": {"8.37 deg": "an input"}})[0].text == "97 to 98.3 %"


def test_every_allowed_input_phrase_is_still_used():
    text = {f: t for f, _, t in prose_blocks()}
    joined: dict[str, str] = {}
    for f, _, t in prose_blocks():
        joined[f] = joined.get(f, "") + "\n" + t
    for file, phrases in allowed_inputs().items():
        assert file in text, f"tests/prose/inputs.yaml names {file}, which is not scanned"
        for phrase, why in phrases.items():
            assert why and why.strip(), f"{file}: {phrase!r} needs the reason it is an input"
            assert phrase in joined[file], f"tests/prose/inputs.yaml: {phrase!r} no longer in {file} (remove it)"


def test_the_generator_docs_list_every_built_in_value():
    doc = (ROOT / "docs/synthetic_patterns.md").read_text(encoding="utf-8")
    block = re.search(r"<!-- ledger-kinds:.*?-->(.*?)<!-- /ledger-kinds -->", doc, re.S).group(1)
    listed = set(re.findall(r"^- `([\w.]+)`", block, re.M))
    values = yaml.safe_load((ROOT / "analysis/reference/dissertation_values.yaml").read_text(encoding="utf-8"))
    built_in = {v["id"] for v in values["values"] if v["kind"] in ("calibration", "by_construction")}
    assert listed == built_in, f"docs/synthetic_patterns.md lists {sorted(listed ^ built_in)} wrongly"
