"""paper_checks.pieces: a long check's pieces on every core, kept on disk and resumed."""
import json

from granukin.paper_checks.pieces import folder, pieces


def square_and_seed(x, seed):
    """A piece: deterministic in its arguments (as a check's piece is in its seed)."""
    import numpy as np
    return {"x2": x * x, "draw": float(np.random.default_rng(seed).normal()), "pair": (x, seed)}


JOBS = [(k, 100 + k) for k in range(5)]


def test_the_same_results_on_one_or_two_processes_as_a_plain_loop(tmp_path):
    want = [json.loads(json.dumps(square_and_seed(*j))) for j in JOBS]
    assert pieces("sec4_unbiased", "quick", tmp_path / "a", square_and_seed, JOBS, workers=1) == want
    assert pieces("sec4_unbiased", "quick", tmp_path / "b", square_and_seed, JOBS, workers=2) == want


def test_finished_pieces_are_read_back_not_run_again(tmp_path):
    first = pieces("sec4_unbiased", "quick", tmp_path, square_and_seed, JOBS, workers=1)
    where = folder("sec4_unbiased", "quick", tmp_path)
    assert sorted(p.name for p in where.iterdir()) == [f"{i}.json" for i in range(5)]
    (where / "3.json").write_text(json.dumps({"kept": True}))     # what a rerun must read back
    (where / "4.json").unlink()                                   # an interrupted piece
    again = pieces("sec4_unbiased", "quick", tmp_path, square_and_seed, JOBS, workers=1)
    assert again[3] == {"kept": True} and again[4] == first[4] and again[:3] == first[:3]
    assert folder("sec4_unbiased", "full", tmp_path) != where     # another size, another folder
