"""Datasets (HDF5, docs/data-format.md) read by the C++ reader, as numpy arrays without copies,
and checkpoint metadata read without torch."""

import io
import json
import pickle
import zipfile

import numpy as np

from . import _core


class Dataset:
    """A dataset file read by rpn's C++ reader (the one `rpn train` uses).

    ds.info            root attributes (task, domain, N, E, P, observation shape, actions, ...)
    ds.arrays          every array as a read-only numpy view, keyed as in docs/data-format.md
    ds.episode(e)      one episode: its steps' arrays sliced, the goal, labels per step
    for ep in ds: ...  every episode in order
    ds.domain          the rpn.Domain (entity and predicate names)
    ds.layout          axes, label columns, units (poses m, boxes px), observation layout
    """

    def __init__(self, path):
        self._d = _core._read_dataset(str(path))
        self.path = str(path)
        self.info = self._d.info
        self.arrays = self._d.arrays()
        self.domain = _core.domain(self.info["domain"])
        # Axes, label-table columns, units and the observation layout of every array (the
        # file's `layout` attribute; computed the same way for files written without it).
        self.layout = self._d.layout

    @property
    def num_episodes(self):
        return self._d.num_episodes

    @property
    def num_steps(self):
        return self._d.num_steps

    def __len__(self):
        return self.num_episodes

    def content_hash(self):
        return self._d.content_hash()

    def step_labels(self, i):
        """The labels of step i: levels (goal, goal_mask, focus, reachable; level 0 is the final
        goal), satisfied rows and dependency rows."""
        a = self.arrays
        l0, l1 = a["steps/level_offset"][i], a["steps/level_offset"][i + 1]
        s0, s1 = a["steps/satisfied_offset"][i], a["steps/satisfied_offset"][i + 1]
        d0, d1 = a["steps/dependency_offset"][i], a["steps/dependency_offset"][i + 1]
        return {
            "goal": a["levels/goal"][l0:l1],
            "goal_mask": a["levels/goal_mask"][l0:l1],
            "focus": a["levels/focus"][l0:l1],
            "reachable": a["levels/reachable"][l0:l1],
            "satisfied": a["labels/satisfied"][s0:s1],
            "dependency": a["labels/dependency"][d0:d1],
        }

    def episode(self, e):
        if not 0 <= e < self.num_episodes:
            raise IndexError(f"episode {e} outside [0, {self.num_episodes})")
        a = self.arrays
        s0, s1 = int(a["episodes/step_offset"][e]), int(a["episodes/step_offset"][e + 1])
        g0, g1 = int(a["episodes/goal_offset"][e]), int(a["episodes/goal_offset"][e + 1])
        goal_atoms = a["episodes/goal_atoms"][g0:g1]
        d = self.domain
        classes = np.full((d.num_entities, d.num_predicates), 2, dtype=np.uint8)
        for ent, p, v in goal_atoms:
            classes[ent, p] = 1 if v else 0
        goal = d.goal_from_classes(classes)
        steps = {k[len("steps/"):]: v[s0:s1] for k, v in a.items()
                 if k in ("steps/action", "steps/observation", "steps/symbolic")}
        steps.update({k[len("extras/"):]: v[s0:s1] for k, v in a.items() if k.startswith("extras/")})
        return {
            "index": int(a["episodes/index"][e]),
            "seed": int(a["episodes/seed"][e]),
            "rejected": int(a["episodes/rejected"][e]),
            "goal_atoms": goal_atoms,
            "goal": goal,
            "first_step": s0,
            "steps": steps,
            "labels": [self.step_labels(i) for i in range(s0, s1)],
        }

    def __iter__(self):
        for e in range(self.num_episodes):
            yield self.episode(e)


def read_dataset(path):
    return Dataset(path)


class _NoTensors(pickle.Unpickler):
    """Reads a checkpoint's data.pkl without torch: tensors become None, TorchScript type tags
    (checkpoints written before weights_only support) are dropped."""

    def find_class(self, module, name):
        if (module, name) == ("torch._utils", "_rebuild_tensor_v2"):
            return lambda *args: None
        if (module, name) == ("torch.jit._pickle", "restore_type_tag"):
            return lambda value, tag: value
        if (module, name) == ("collections", "OrderedDict"):
            import collections
            return collections.OrderedDict
        if module == "torch" and name.endswith("Storage"):
            return name
        raise pickle.UnpicklingError(f"unexpected class {module}.{name} in a checkpoint")

    def persistent_load(self, pid):
        return None


def checkpoint_metadata(path):
    """The metadata JSON of an rpn checkpoint (model config, training config, hashes, epoch)."""
    try:
        with zipfile.ZipFile(str(path)) as z:
            pkl = next(n for n in z.namelist() if n.endswith("/data.pkl"))
            root = _NoTensors(io.BytesIO(z.read(pkl))).load()
    except (OSError, zipfile.BadZipFile, StopIteration, pickle.UnpicklingError) as e:
        raise _core.Error(f"checkpoint {path}: not a readable checkpoint ({e})") from None
    if not isinstance(root, dict) or root.get("format") != "rpn-checkpoint":
        raise _core.Error(f"checkpoint {path}: not an rpn checkpoint (missing format tag)")
    return json.loads(root["metadata"])
