"""Planners from Python: plans with traces, and rpn.evaluate giving rpn eval's numbers."""

import json

import pytest

import rpn
from conftest import run_rpn

NUMBERS = ("success_rate", "subgoal_completion", "outcomes_hash", "per_seed", "decisions",
           "primitive_actions", "planner_calls", "outcome_rate", "expert_rejections")


def numbers(report):
    return {k: report[k] for k in NUMBERS if k in report}


def test_oracle_plan_has_a_round_by_round_trace():
    env = rpn.make("doorkey-d6")
    env.reset(seed=1)
    plan = rpn.oracle_planner(env).plan(env)
    assert plan["status"] == "subgoal" and isinstance(plan["subgoal"], rpn.Goal)
    last = plan["trace"][-1]
    assert last["reachable"] and last["focus"] == plan["subgoal"].text
    for r in plan["trace"]:
        assert set(r) >= {"depth", "goal", "atoms", "satisfied", "blocks", "focus",
                          "precondition", "p_reachable", "reachable", "serialization"}
    assert "depth 0" in plan["text"] or "0" in plan["text"]
    # An explicit goal.
    plan2 = rpn.oracle_planner(env).plan(env, env.goal.text)
    assert plan2["subgoal"] == plan["subgoal"]


@pytest.mark.parametrize("planner", ["oracle", "rpn"])
def test_evaluate_gives_the_numbers_of_rpn_eval(planner, grid_checkpoints, workdir):
    spec = "oracle" if planner == "oracle" else str(grid_checkpoints["rpn"])
    out = workdir / f"eval-{planner}.json"
    args = ["eval", "--task", "doorkey-d2", "--trials", 20, "--seeds", 2, "--seed", 3, "--out",
            out, "--force"]
    args += ["--planner", "oracle"] if planner == "oracle" else ["--model", spec]
    cli = run_rpn(*args)
    report = rpn.evaluate("doorkey-d2", spec, trials=20, seeds=2, seed=3)
    want = json.loads(out.read_text())
    assert numbers(report) == numbers(want)
    assert report["text"].splitlines()[1:] != [] and "success" in report["text"].lower()
    # Workers do not change the numbers.
    assert numbers(rpn.evaluate("doorkey-d2", spec, trials=20, seeds=2, seed=3,
                                workers=2)) == numbers(want)
    assert cli.stdout.startswith(report["text"].splitlines()[0])


def test_learned_planner_plans_and_reports_its_model(grid_checkpoints):
    env = rpn.make("doorkey-d2")
    env.reset(seed=0)
    p = rpn.load_planner(grid_checkpoints["rpn"])
    assert p.name == "rpn" and p.task == "doorkey-d2"
    assert p.model["kind"] == "rpn" and len(p.model["sha256"]) == 64
    plan = p.plan(env)
    assert plan["status"] in ("subgoal", "all_sat", "no_prec", "max_iter", "All Sat",
                              "No Prec", "Max Iter") or plan["status"]
    assert plan["trace"]


def test_planner_errors_carry_the_cli_messages(workdir):
    missing = workdir / "missing.pt"
    cli = run_rpn("eval", "--task", "doorkey-d2", "--model", missing, check=False)
    assert cli.returncode == 2
    with pytest.raises(rpn.Error) as e:
        rpn.load_planner(missing, "doorkey-d2")
    assert str(e.value) in cli.stderr
    with pytest.raises(rpn.Error, match="serialization"):
        rpn.oracle_planner("doorkey-d2", serialization="nope")
    with pytest.raises(rpn.Error, match="unknown task|nope"):
        rpn.evaluate("nope")
