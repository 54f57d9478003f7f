#!/usr/bin/python3
"""Why does a checkpoint's precondition (preimage) head fail? On random steps of a dataset:
the exact-preimage rate (every cell right) per focus pattern with an example of a wrong
prediction, and the first layer's dead units and Null-channel offsets (docs/decisions.md T-12).

usage: PYTHONPATH=build/python /usr/bin/python3 scripts/diagnose_preimage.py CKPT DATA.h5 [STEPS]

Reads the dataset lazily with h5py (a full-scale kitchen file is never loaded whole) and runs the
checkpoint with rpn.torch on one thread. Deterministic: the steps are drawn with seed 1.
"""
import collections
import sys

import h5py
import numpy as np
import torch

import rpn.torch as rt


def main():
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__.strip().splitlines()[3])
    ckpt, data = sys.argv[1], sys.argv[2]
    nsteps = int(sys.argv[3]) if len(sys.argv) == 4 else 400
    torch.set_num_threads(1)
    model = rt.load(ckpt)
    if not hasattr(model, "preimage"):
        sys.exit(f"{ckpt}: a {model.config['kind']} model has no preimage head")
    f = h5py.File(data, "r")
    entities = [e.decode() if isinstance(e, bytes) else str(e) for e in f.attrs["entity_names"]]
    predicates = [p.decode() if isinstance(p, bytes) else str(p) for p in f.attrs["predicate_names"]]
    lo = f["steps/level_offset"][()]
    goal, mask, focus = f["levels/goal"], f["levels/goal_mask"], f["levels/focus"]
    crop_index, pixels = f["steps/crop_index"], f["crops/pixels"]
    steps = np.sort(np.random.default_rng(1).choice(len(lo) - 1, size=min(nsteps, len(lo) - 1),
                                                    replace=False))

    def atoms(values, cells):
        return " & ".join(sorted(("" if values[e, p] else "!") + f"{predicates[p]}({entities[e]})"
                                 for e, p in zip(*np.nonzero(cells))))

    def pattern(text):  # one pattern per ingredient-free shape of the regression
        for name in ("cabbage", "tomato", "pumpkin", "pear", "orange", "banana"):
            text = text.replace(name, "x")
        return text

    total, right, example = collections.Counter(), collections.Counter(), {}
    hidden = []
    first = model.preimage.mlp[0]
    with torch.no_grad():
        for i in steps:
            levels = lo[i + 1] - lo[i]
            if levels < 2:
                continue
            obs = np.stack([pixels[j] for j in crop_index[i]])[None]
            feats = model.encode(rt.states_from_observations(obs))
            g, m, fo = (a[lo[i]:lo[i + 1]] for a in (goal, mask, focus))
            for level in range(levels - 1):
                classes = np.where(fo[level] > 0, g[level], 2).astype(np.int64)
                target = np.where(m[level + 1] > 0, g[level + 1], 2)
                one_hot = rt.goal_one_hot(classes[None])
                logits = model.preimage_logits(feats, one_hot.reshape(1, -1))
                pred = logits.reshape(target.shape + (3,)).argmax(-1).numpy()
                key = pattern(atoms(g[level], fo[level])) + "  ->  " + \
                    pattern(atoms(g[level + 1], m[level + 1]))
                total[key] += 1
                if np.array_equal(pred, target):
                    right[key] += 1
                elif key not in example:
                    example[key] = atoms(pred == 1, pred != 2) or "(nothing)"
                # The raw one-hot: a T-12 model's Null-channel weights are 0, so this is its input.
                x = torch.cat([feats.objects.reshape(1, -1), one_hot.reshape(1, -1)], 1)
                hidden.append(torch.relu(first(x))[0].numpy())
    n, ok = sum(total.values()), sum(right.values())
    print(f"{ckpt} on {data}: {n} (step, level) samples of {len(steps)} steps, "
          f"exact preimage {100.0 * ok / max(n, 1):.1f} %")
    for key in sorted(total, key=lambda k: right[k] - total[k]):
        if right[key] < total[key]:
            print(f"  {right[key]:5d}/{total[key]:<5d} right  {key}\n"
                  f"                e.g. predicted {example[key]}")
    print(f"  patterns always right: {sum(1 for k in total if right[k] == total[k])} of {len(total)}")
    h = np.array(hidden)
    w = first.weight.detach().numpy()
    objects_in = w.shape[1] - 3 * len(entities) * len(predicates)
    null_offsets = w[:, objects_in:].reshape(w.shape[0], -1, 3)[:, :, 2].sum(1)
    print(f"first layer: {int((h.max(0) <= 0).sum())} of {h.shape[1]} units dead on these "
          f"inputs; summed Null-channel weights per unit {null_offsets.min():.2f} .. "
          f"{null_offsets.max():.2f} (0 with the T-12 input)")


if __name__ == "__main__":
    main()
