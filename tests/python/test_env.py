"""rpn.make: Gymnasium's API shape, checked by our own version of gymnasium.utils.env_checker's
checks (Gymnasium is not in Debian), plus determinism, dataset replay and macro steps."""


import numpy as np
import pytest

import rpn
from conftest import run_rpn

GRID_TASKS = [t["name"] for t in rpn.tasks() if t["domain"] != "kitchen"]
KITCHEN_TASKS = [t["name"] for t in rpn.tasks() if t["domain"] == "kitchen"]


def check_env(env, seed=3):
    """The checks of gymnasium.utils.env_checker.check_env that apply without Gymnasium:
    reset's signature and return, seeding determinism, observation in observation_space,
    step's 5-tuple and its types, render's array, action_space.sample() is a valid action."""
    # reset(seed=None, options=None) -> (obs, info)
    doc = env.reset.__doc__ or ""
    assert "seed" in doc and "options" in doc, doc
    out = env.reset(seed=seed)
    assert isinstance(out, tuple) and len(out) == 2
    obs, info = out
    assert isinstance(info, dict)
    assert isinstance(obs, np.ndarray) and obs in env.observation_space, (obs.shape, obs.dtype)
    # Seeding: the same seed, the same observation; reset() without a seed continues a
    # deterministic sequence.
    obs2, _ = env.reset(seed=seed)
    assert np.array_equal(obs, obs2)
    a1, _ = env.reset()
    env.reset(seed=seed)
    a2, _ = env.reset()
    assert np.array_equal(a1, a2)
    env.reset(seed=seed, options=None)
    # step(action) -> (obs, reward, terminated, truncated, info)
    env.action_space.seed(seed)
    action = env.action_space.sample()
    assert action in env.action_space
    result = env.step(action)
    assert isinstance(result, tuple) and len(result) == 5
    obs, reward, terminated, truncated, info = result
    assert obs in env.observation_space
    assert isinstance(reward, float) and reward in (0.0, 1.0)
    assert isinstance(terminated, bool) and isinstance(truncated, bool)
    assert isinstance(info, dict)
    # render() -> (H x W x 3) uint8
    frame = env.render()
    assert isinstance(frame, np.ndarray) and frame.dtype == np.uint8
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.shape[0] > 0
    env.close()


@pytest.mark.parametrize("task", GRID_TASKS)
def test_grid_envs_pass_the_env_checks(task):
    env = rpn.make(task)
    check_env(env)
    assert isinstance(env.action_space, rpn.Discrete) and env.action_space.n == 7
    assert env.action_names[env.done_action] == "done"
    obs, info = env.reset(seed=0)
    assert obs.dtype == np.uint8 and obs.shape == env.observation_space.shape
    e, p = env.domain.num_entities, env.domain.num_predicates
    assert info["symbolic_state"].shape == (e, p)
    assert info["goal_classes"].shape == (e, p)
    assert rpn.parse_goal(task, info["goal"]) == env.goal


def test_every_task_of_rpn_list_is_makeable():
    listed = [line.split()[0] for line in run_rpn("list").stdout.splitlines()
              if line.startswith("  ")]
    assert listed == [t["name"] for t in rpn.tasks()]
    for name in listed:
        env = rpn.make(name)
        assert env.task == name


@pytest.mark.skipif(not KITCHEN_TASKS, reason="built without Kitchen 3D")
def test_kitchen_env_passes_the_env_checks_with_macro_steps():
    env = rpn.make(KITCHEN_TASKS[0], teleport=True)
    assert isinstance(env.action_space, rpn.Text)
    check_env(env)
    obs, info = env.reset(seed=0)
    assert obs.shape == (18, 24, 24, 3)
    assert env.extras()["boxes"].shape == (18, 4)
    with pytest.raises(rpn.Error, match="no primitive actions"):
        env.step(1)
    # The ground-truth planner's subgoals, as macro steps, solve instances (some draws have no
    # solution for the controllers, as in rpn generate, which redraws them).
    planner = rpn.oracle_planner(env)
    solved = 0
    for seed in range(4):
        env.reset(seed=seed)
        for _ in range(env.max_planner_calls):
            plan = planner.plan(env)
            assert plan["status"] == "subgoal", plan["text"]
            obs, reward, terminated, truncated, info = env.step(plan["subgoal"])
            assert info["macro_status"] in ("ok", "controller_failure"), info["macro_detail"]
            if terminated or truncated or info["macro_status"] != "ok":
                break
        if terminated:
            assert reward == 1.0 and env.holds(env.goal)
            solved += 1
    assert solved >= 2


def test_a_dataset_episode_replays_from_its_seed(grid_data):
    """Every step of a generated episode, replayed through env.step from episodes/seed, gives the
    recorded observation and symbolic state."""
    data, _ = grid_data
    ds = rpn.read_dataset(data)
    env = rpn.make(ds.info["task"])
    for ep in list(ds)[:5]:
        obs, info = env.reset(seed=ep["seed"])
        steps = ep["steps"]
        for t, action in enumerate(steps["action"]):
            assert np.array_equal(obs, steps["observation"][t]), t
            assert np.array_equal(info["symbolic_state"], steps["symbolic"][t]), t
            obs, reward, terminated, truncated, info = env.step(int(action))
        assert terminated and reward == 1.0


def test_seeds_cover_the_whole_uint64_range():
    env = rpn.make("doorkey-d2")
    obs, info = env.reset(seed=2**64 - 1)
    assert info["seed"] == 2**64 - 1 and env.episode_seed == 2**64 - 1
    r = run_rpn("render", "--task", "doorkey-d2", "--seed", 2**64 - 1)
    assert "seed 18446744073709551615" in r.stdout
    assert env.render_text() in r.stdout
    bad = run_rpn("render", "--task", "doorkey-d2", "--seed", 2**64, check=False)
    assert bad.returncode == 2 and "outside [0, 18446744073709551615]" in bad.stderr
    with pytest.raises(TypeError):
        env.reset(seed=-1)


def test_every_command_takes_uint64_seeds(workdir, grid_data):
    data, val = grid_data
    top = 2**64 - 1
    run_rpn("train", "--model", "e2e", "--data", data, "--val", val, "--epochs", 1, "--seed", top,
            "--out", workdir / "seed-top", "--quiet")
    import rpn.torch
    assert rpn.torch.load(workdir / "seed-top" / "best.pt").metadata["train"]["seed"] == top
    for args in (("train", "--model", "e2e", "--data", data, "--val", val, "--out",
                  workdir / "seed-bad"),
                 ("reproduce", "grid", "--out", workdir / "seed-bad"),
                 ("bench", "train", "--steps", 1)):
        bad = run_rpn(*args, "--seed", 2**64, check=False)
        assert bad.returncode == 2, args
        assert "outside [0, 18446744073709551615]" in bad.stderr, bad.stderr
        assert len(bad.stderr.strip().splitlines()) == 1, bad.stderr


def test_macro_steps_with_the_oracle_planner_solve_an_episode():
    env = rpn.make("doorkey-d2")
    env.reset(seed=7)
    planner = rpn.oracle_planner("doorkey-d2")
    for _ in range(env.max_planner_calls):
        plan = planner.plan(env)
        assert plan["status"] == "subgoal", plan["text"]
        assert plan["trace"] and plan["trace"][0]["depth"] == 0
        obs, reward, terminated, truncated, info = env.step(plan["subgoal"])
        assert info["macro_status"] == "ok"
        if terminated:
            break
    assert terminated and reward == 1.0 and env.holds(env.goal)


def test_errors_are_rpn_errors_with_the_cli_messages():
    cli = run_rpn("render", "--task", "nope", check=False)
    assert cli.returncode == 2
    with pytest.raises(rpn.Error) as e:
        rpn.make("nope")
    assert str(e.value) in cli.stderr
    assert issubclass(rpn.Error, ValueError)
    env = rpn.make("doorkey-d2")
    with pytest.raises(rpn.Error, match="reset"):
        env.step(0)
    env.reset(seed=0)
    with pytest.raises(rpn.Error, match="outside"):
        env.step(7)
    with pytest.raises(rpn.Error, match="expected"):
        env.step("Open(door_red")


def test_observations_are_not_copied_on_the_python_side():
    env = rpn.make("doorkey-d2")
    obs, _ = env.reset(seed=0)
    assert obs.flags["OWNDATA"] is False and obs.base is not None  # owned by the C++ buffer
    assert obs.flags["C_CONTIGUOUS"]


def test_version_and_completion():
    r = run_rpn("--version")
    assert r.stdout.startswith(f"rpn {rpn.__version__} (git ")
    assert rpn.git_revision in r.stdout
    script = run_rpn("completion", "bash").stdout
    for c in ("eval", "plan", "render", "generate", "completion"):
        assert c in script.split("compgen -W \"")[1].split("\"")[0].split()
    assert "doorkey-d6" in script and "complete -F _rpn rpn" in script
