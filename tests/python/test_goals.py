"""Goals in the paper's notation: parse, format, validate, tensors."""

import numpy as np
import pytest

import rpn
from conftest import run_rpn


def test_parse_format_round_trip_and_tensors():
    d = rpn.domain("doorkey")
    g = rpn.parse_goal("doorkey-d6", "!Locked(door_red)  ∧ Open(door_red)")
    assert g.text == rpn.format_goal(g) == rpn.parse_goal(d, g.text).text
    assert len(g) == 2 and g.domain.name == "doorkey"
    c = g.classes()
    assert c.shape == (d.num_entities, d.num_predicates) and c.dtype == np.uint8
    assert set(np.unique(c)) == {0, 1, 2}
    oh = g.one_hot()
    assert oh.shape == c.shape + (3,) and np.array_equal(oh.argmax(-1), c)
    assert d.goal_from_classes(c) == g
    for e, p, v in g.atoms:
        assert c[e, p] == (1 if v else 0)
        assert d.entities[e] == "door_red" and d.predicates[p] in ("Open", "Locked")


def test_validate_gives_the_cli_message():
    bad = "Open(door_red"
    msg = rpn.validate_goal("doorkey", bad)
    cli = run_rpn("goal", "--domain", "doorkey", bad, check=False)
    assert cli.returncode == 2 and msg and msg in cli.stderr
    assert rpn.validate_goal("doorkey", "Open(door_red)") is None
    with pytest.raises(rpn.Error, match="expected"):
        rpn.parse_goal("doorkey", bad)
    with pytest.raises(rpn.Error):
        rpn.domain("nope")


def test_kitchen_goals_have_pair_entities():
    if "kitchen" not in [t["domain"] for t in rpn.tasks()]:
        pytest.skip("built without Kitchen 3D")
    d = rpn.domain("kitchen")
    g = d.parse_goal("On(tomato, pot)")
    (e, p, v), = g.atoms
    assert e >= d.num_objects and d.predicate_arities[p] == 2
    assert g.classes().shape == (d.num_entities, d.num_predicates)
