"""rpn: Regression Planning Networks from Python (docs/python.md).

    import rpn
    env = rpn.make("doorkey-d2")
    obs, info = env.reset(seed=0)
    planner = rpn.oracle_planner("doorkey-d2")      # or rpn.load_planner("runs/x/best.pt")
    result = planner.plan(env)                       # subgoal + round-by-round trace
    obs, reward, terminated, truncated, info = env.step(result["subgoal"])

The environments have Gymnasium's shape (reset / step / render, action_space,
observation_space) without depending on Gymnasium. `step` takes a primitive action (an int; grid
tasks) or a subgoal (a macro step: str in the paper's notation or an rpn.Goal). The reward is 1.0
when the task's final goal holds after the step, else 0.0; `terminated` is the same condition.
Errors that the CLI reports as usage or input errors raise rpn.Error (a ValueError) with the
CLI's message.
"""

from . import _core
from ._core import Domain, Env, Error, Goal, Planner, domain, git_revision, tasks
from .spaces import Box, Dict, Discrete, Text
from .data import Dataset, read_dataset

__version__ = _core.__version__
__all__ = [
    "Box", "Dataset", "Dict", "Discrete", "Domain", "Env", "Error", "Goal", "Planner", "Text",
    "domain", "evaluate", "format_goal", "load_planner", "make", "oracle_planner", "parse_goal",
    "read_dataset", "tasks", "validate_goal",
]


def _task_names():
    return [t["name"] for t in _core.tasks()]


def make(task, *, teleport=False, render_mode="rgb_array"):
    """An environment of a task of `rpn list` (e.g. "doorkey-d6", "kitchen-i3-d2").

    teleport: kitchen only; skip motion planning inside macros (dataset generation's fidelity).
    """
    if render_mode not in ("rgb_array", None):
        raise Error(f"make: render_mode '{render_mode}' is not supported (rgb_array)")
    env = _core._make_env(task, teleport=teleport)
    dom = env.domain
    shape = tuple(env.observation_shape)
    e, p = dom.num_entities, dom.num_predicates
    high = 1 if len(shape) == 2 else 255
    env.observation_space = Box(0, high, shape, "uint8")
    if env.has_primitive_actions:
        env.action_space = Discrete(len(env.action_names))
    else:
        env.action_space = Text(dom)
    env.macro_space = Text(dom)
    env.symbolic_state_space = Box(0, 1, (e, p), "uint8")
    env.render_mode = render_mode
    env.metadata = {"render_modes": ["rgb_array"], "render_fps": 4}
    env.spec = None
    env.reward_range = (0.0, 1.0)
    env.unwrapped = env
    env.np_random = None
    return env


def _domain_of(domain_or_task):
    if isinstance(domain_or_task, Domain):
        return domain_or_task
    names = {t["name"]: t["domain"] for t in _core.tasks()}
    return _core.domain(names.get(domain_or_task, domain_or_task))


def parse_goal(domain_or_task, text):
    """A goal in the paper's notation ("Open(door_red) & !Locked(door_red)") -> rpn.Goal."""
    return _domain_of(domain_or_task).parse_goal(text)


def format_goal(goal):
    """The canonical text of a goal (atoms in entity, predicate order joined by ' & ')."""
    return goal.text


def validate_goal(domain_or_task, text):
    """None when the text is a valid goal of the domain, else the error message (one line)."""
    try:
        _domain_of(domain_or_task).parse_goal(text)
        return None
    except Error as e:
        return str(e)


def _env_task(task_or_env):
    return task_or_env.task if isinstance(task_or_env, Env) else task_or_env


def oracle_planner(task, *, serialization="paper", max_depth=10):
    """The ground-truth planner (`rpn eval --planner oracle`) for a task or env."""
    return _core._make_planner("oracle", None, _env_task(task), serialization, max_depth, False)


def load_planner(checkpoint, task=None, *, serialization="paper", max_depth=10,
                 plain_torch=False):
    """The planner of a checkpoint (`rpn eval --model FILE`), checked against a task or env
    (default: the checkpoint's training task)."""
    if task is None:
        from .data import checkpoint_metadata
        task = checkpoint_metadata(checkpoint)["model"]["task"]
    return _core._make_planner("model", str(checkpoint), _env_task(task), serialization,
                               max_depth, plain_torch)


def evaluate(task, planner="oracle", *, trials=1000, seeds=5, seed=0, workers=1, max_calls=0,
             serialization="paper", max_depth=10, plain_torch=False, progress=False):
    """`rpn eval`: `planner` is "oracle", a checkpoint path or an rpn.Planner. Returns the results
    JSON of `rpn eval --out` as a dict, plus "text" (the table rpn eval prints)."""
    if isinstance(planner, Planner):
        if planner.task != task:
            raise Error(f"evaluate: the planner was made for '{planner.task}', not '{task}'")
        p = planner
    elif planner == "oracle":
        p = oracle_planner(task, serialization=serialization, max_depth=max_depth)
    else:
        p = load_planner(planner, task, serialization=serialization, max_depth=max_depth,
                         plain_torch=plain_torch)
    return _core._evaluate(p, task, trials, seeds, seed, workers, max_calls, progress)


def load_predictor(checkpoint):
    """Raw network outputs of a checkpoint through the C++ (libtorch) networks, batch 1:
    set_state(obs), satisfied(atoms), dependency(atoms), preimage_reachable(classes),
    subgoal(classes), focus(classes). For parity checks against rpn.torch."""
    if not _core.with_torch:
        raise Error("this rpn was built without libtorch (RPN_WITH_TORCH=OFF)")
    return _core._load_predictor(str(checkpoint))
