"""scripts/folder_eval_table.py: one markdown row per ``hdrl eval --scenario FOLDER --json`` file."""

import importlib.util
import json
from pathlib import Path

ROOT = Path(__file__).parents[2]
spec = importlib.util.spec_from_file_location("folder_eval_table", ROOT / "scripts" / "folder_eval_table.py")
script = importlib.util.module_from_spec(spec)
spec.loader.exec_module(script)


def _layout(reward, greedy, oracle, landed_rate=1.0, collisions=0.0, file="x.yaml"):
    def summary(x):
        return {"reward": {"mean": x}}

    return {"file": file, "reward": {"mean": reward}, "landed_rate": landed_rate, "collisions": {"mean": collisions},
            "references": {"greedy": summary(greedy), "oracle": summary(oracle)}}


def test_a_row_counts_the_criterion_per_layout_and_averages_the_rewards(tmp_path, capsys):
    # layout a: 100 >= greedy 90, 100 >= 0.95 * 105 = 99.75, landed -> passes all three
    # layout b: 80 < greedy 85, 80 < 0.95 * 90 = 85.5, one collision -> misses all three
    # layout c: 95 = greedy 95 (a tie counts), 95 < 0.95 * 101 = 95.95 -> only below the oracle share
    path = tmp_path / "e.json"
    path.write_text(json.dumps({"folder": "mine", "layouts": [_layout(100, 90, 105), _layout(80, 85, 90, 1.0, 1.0),
                                                              _layout(95, 95, 101)]}))
    # means: reward (100 + 80 + 95) / 3 = 91.67, greedy (90 + 85 + 95) / 3 = 90.0, oracle (105 + 90 + 101) / 3 = 98.67
    assert script.main([f"m={path}"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[-1] == "| m | mine | 3 | 91.7 | 2 / 3 | 1 / 3 | 2 / 3 | 90.0 | 98.7 |"
    assert script.main([str(path)]) == 2  # NAME=FILE wanted


def test_a_file_without_references_takes_those_of_an_earlier_file_of_the_same_layouts(tmp_path, capsys):
    with_refs = tmp_path / "a.json"
    with_refs.write_text(json.dumps({"folder": "mine", "layouts": [_layout(100, 90, 105, file="p.yaml"),
                                                                   _layout(80, 85, 90, file="q.yaml")]}))
    bare = tmp_path / "b.json"  # hdrl eval --references none on the same two files
    bare.write_text(json.dumps({"folder": "mine", "layouts": [
        {"file": name, "reward": {"mean": x}, "landed_rate": 1.0, "collisions": {"mean": 0.0}, "references": {}}
        for name, x in (("p.yaml", 89.0), ("q.yaml", 86.0))]}))
    # b against a's references: p 89 < greedy 90, 89 < 0.95 * 105 = 99.75; q 86 >= greedy 85,
    # 86 >= 0.95 * 90 = 85.5; means (89 + 86) / 2 = 87.5, greedy 87.5, oracle 97.5
    assert script.main([f"a={with_refs}", f"b={bare}"]) == 0
    assert capsys.readouterr().out.splitlines()[-1] == "| b | mine | 2 | 87.5 | 1 / 2 | 1 / 2 | 2 / 2 | 87.5 | 97.5 |"
    try:  # alone it has nothing to compare with
        script.main([f"b={bare}"])
        raise AssertionError("no error")
    except SystemExit as exc:
        assert "no greedy and oracle references" in str(exc)
