"""PyTorch modules of rpn's planner networks, with the C++ networks' parameter names, so a
checkpoint's state_dict loads with load_state_dict (strict) and the outputs equal the C++ ones
(docs/python.md; tests/python/test_torch.py checks every head to 1e-5).

    import rpn.torch
    model = rpn.torch.load("runs/x/best.pt")      # RPN / SSOnly / RPOnly / E2E, eval mode
    states = rpn.torch.states_from_observations(obs_batch)   # uint8 observations -> float input
    f = model.encode(states)
    logits = model.preimage(f, focus_one_hot)      # (B x E x P x 3)
    rpn.torch.save(model, "finetuned.pt")          # loadable by `rpn eval --model`

Notation: B batch, N objects, D per-object features, E entities, F per-entity features,
P predicates. Goal tensors are one-hot (B x E x P x 3) in class order (False, True, Null).
Checkpoints are read with torch.load(weights_only=True), and their checksum and finite values
are verified as the C++ loader does (docs/data-format.md "Checkpoints").
"""

import copy
import hashlib
import json
import os
import struct
import sys
import tempfile

import torch
from torch import nn
from torch.nn import functional as F

CHECKPOINT_FORMAT = "rpn-checkpoint"
CHECKPOINT_VERSION = 2         # written; versions 1 (no checksum) .. 2 are read
OLDEST_CHECKPOINT_VERSION = 1
KINDS = ("rpn", "ss-only", "rp-only", "e2e")


class Mlp(nn.ModuleList):
    """Linear(in, h1), ReLU, ..., Linear(h_last, out); children named 0, 1, ... (Linear layers
    only, as in the C++ module)."""

    def __init__(self, n_in, n_out, hidden, output_relu=False):
        widths = list(hidden) + [n_out]
        layers, prev = [], n_in
        for w in widths:
            layers.append(nn.Linear(prev, w))
            prev = w
        super().__init__(layers)
        self.output_relu = output_relu

    def forward(self, x):
        for i, layer in enumerate(self):
            x = layer(x)
            if i + 1 < len(self) or self.output_relu:
                x = torch.relu(x)
        return x


class ImageEncoder(nn.Module):
    """(M x 3 x 24 x 24) in [0, 1] -> (M x out): three Conv3x3 + max-pool 2 + ReLU stages
    (64, 128, 32 channels), flatten 288, Linear(288, out), ReLU."""

    def __init__(self, out=32):
        super().__init__()
        self.conv1 = nn.Conv2d(3, 64, 3, stride=1, padding=1)
        self.conv2 = nn.Conv2d(64, 128, 3, stride=1, padding=1)
        self.conv3 = nn.Conv2d(128, 32, 3, stride=1, padding=1)
        self.fc = nn.Linear(288, out)

    def forward(self, images):
        h = torch.relu(F.max_pool2d(self.conv1(images), 2, 2))  # (M x 64 x 12 x 12)
        h = torch.relu(F.max_pool2d(self.conv2(h), 2, 2))       # (M x 128 x 6 x 6)
        h = torch.relu(F.max_pool2d(self.conv3(h), 2, 2))       # (M x 32 x 3 x 3)
        return torch.relu(self.fc(h.flatten(1)))                # (M x out)


def entity_features(objects, num_entities):
    """objects (B x N x D) -> (B x E x F): unchanged when E = N; else unary entity i is
    [f_i, 0] and pair (i, j) at row N + i*N + j is [f_i, f_j]."""
    b, n, d = objects.shape
    if num_entities == n:
        return objects
    assert num_entities == n + n * n, f"E={num_entities} is neither N={n} nor N+N^2"
    unary = torch.cat([objects, torch.zeros_like(objects)], 2)
    fi = objects.unsqueeze(2).expand(b, n, n, d)
    fj = objects.unsqueeze(1).expand(b, n, n, d)
    pairs = torch.cat([fi, fj], 3).reshape(b, n * n, 2 * d)
    return torch.cat([unary, pairs], 1)


def gather_rows(x, idx):
    """Rows idx[b] of x[b]: x (B x E x F), idx (B) int64 -> (B x F)."""
    return x.gather(1, idx.view(-1, 1, 1).expand(x.shape[0], 1, x.shape[2])).squeeze(1)


def goal_input(goal, null_input):
    """A goal one-hot (... x 3) as network input: the Null channel zeroed unless `null_input`
    (config goal_null_input; docs/decisions.md T-12, whose checkpoints hold 0 weights there)."""
    if null_input:
        return goal
    return goal * torch.tensor([1.0, 1.0, 0.0], dtype=goal.dtype, device=goal.device)


class GoalHead(nn.Module):
    """MLP(N*D + 3EP -> hidden -> 3EP) on [flatten(objects), flatten(goal one-hot)]."""

    def __init__(self, object_inputs, cells, hidden, null_input=True):
        super().__init__()
        self.mlp = Mlp(object_inputs + 3 * cells, 3 * cells, hidden)
        self.null_input = null_input

    def forward(self, objects, goal):
        b = objects.shape[0]
        x = torch.cat([objects.reshape(b, -1), goal_input(goal, self.null_input).reshape(b, -1)], 1)
        return self.mlp(x).view(goal.shape)


class FlatReachable(nn.Module):
    """The grid RPN's reachable head: MLP(N*D + 3EP -> hidden -> 2)."""

    def __init__(self, object_inputs, cells, hidden, null_input=True):
        super().__init__()
        self.mlp = Mlp(object_inputs + 3 * cells, 2, hidden)
        self.null_input = null_input

    def forward(self, objects, entities, focus):
        b = objects.shape[0]
        focus = goal_input(focus, self.null_input)
        return self.mlp(torch.cat([objects.reshape(b, -1), focus.reshape(b, -1)], 1))


class PooledReachable(nn.Module):
    """Per-entity [feature, focus symbols (3P, or Linear(3P -> S) + ReLU)] -> h1 -> h2 (ReLU),
    max over entities, h2 -> h2 -> 2."""

    def __init__(self, entity_features, num_predicates, symbol_encoder, h1, h2, null_input=True):
        super().__init__()
        self.num_predicates = num_predicates
        self.null_input = null_input
        sym = 3 * num_predicates
        if symbol_encoder > 0:
            self.symbols = nn.Linear(sym, symbol_encoder)
            sym = symbol_encoder
        else:
            self.symbols = None
        self.encoder = Mlp(entity_features + sym, h2, [h1], output_relu=True)
        self.output = Mlp(h2, 2, [h2])

    def forward(self, objects, entities, focus):
        b, e = entities.shape[:2]
        sym = goal_input(focus, self.null_input).reshape(b, e, 3 * self.num_predicates)
        if self.symbols is not None:
            sym = torch.relu(self.symbols(sym))
        h = self.encoder(torch.cat([entities, sym], 2))
        return self.output(h.max(1)[0])


class AtomHead(nn.Module):
    """Satisfied (entity_inputs F, symbols 2P) / dependency (2F, 4P) head; the symbols go
    through Linear + ReLU first when symbol_encoder > 0."""

    def __init__(self, entity_inputs, symbols, symbol_encoder, hidden):
        super().__init__()
        sym = symbols
        if symbol_encoder > 0:
            self.encoder = nn.Linear(symbols, symbol_encoder)
            sym = symbol_encoder
        else:
            self.encoder = None
        self.mlp = Mlp(entity_inputs + sym, 2, hidden)

    def forward(self, entities, symbols):
        sym = symbols if self.encoder is None else torch.relu(self.encoder(symbols))
        return self.mlp(torch.cat([entities, sym], 1))


class Features:
    """Object and entity features of a batch: objects (B x N x D), entities (B x E x F)."""

    def __init__(self, objects, entities):
        self.objects = objects
        self.entities = entities


class PlannerNet(nn.Module):
    """One planner network of any kind, built from a checkpoint's model config (a dict:
    kind, num_objects, num_entities, num_predicates, observation_shape, hidden, symbol_encoder,
    image_encoding, pooled_reachable, reachable_hidden1, reachable_hidden2, optional goal_null_input). Use the kind's
    class (RPN, SSOnly, RPOnly, E2E) or make_model(config)."""

    kind = None

    def __init__(self, config):
        super().__init__()
        config = dict(config)
        if self.kind is not None and config.get("kind", self.kind) != self.kind:
            raise ValueError(f"a '{config['kind']}' config for the {type(self).__name__} class")
        self.config = config
        kind = config["kind"]
        if kind not in KINDS:
            raise ValueError(f"model kind '{kind}' is not one of {', '.join(KINDS)}")
        n, e, p = config["num_objects"], config["num_entities"], config["num_predicates"]
        shape = list(config["observation_shape"])
        self.images = len(shape) == 4
        d = config["image_encoding"] if self.images else shape[1]
        f = d if e == n else 2 * d
        cells, objects_in, hidden = e * p, n * d, list(config["hidden"])
        sym = config.get("symbol_encoder", 0)
        null_input = config.get("goal_null_input", True)
        self.num_objects, self.num_entities, self.num_predicates = n, e, p
        if self.images:
            self.encoder = ImageEncoder(config["image_encoding"])
        heads = {
            "rpn": ("preimage", "reachable", "satisfied", "dependency"),
            "ss-only": ("subgoal", "satisfied", "dependency"),
            "rp-only": ("focus", "preimage", "reachable"),
            "e2e": ("subgoal",),
        }[kind]
        self.heads = heads
        for h in heads:
            if h in ("preimage", "subgoal", "focus"):
                setattr(self, h, GoalHead(objects_in, cells, hidden, null_input))
            elif h == "reachable":
                if config.get("pooled_reachable", False):
                    self.reachable = PooledReachable(f, p, sym, config["reachable_hidden1"],
                                                     config["reachable_hidden2"], null_input)
                else:
                    self.reachable = FlatReachable(objects_in, cells, hidden, null_input)
            elif h == "satisfied":
                self.satisfied = AtomHead(f, 2 * p, sym, hidden)
            else:
                self.dependency = AtomHead(2 * f, 4 * p, sym, hidden)

    def encode(self, states):
        """states: raw (B x N x D) floats, or images (B x N x 3 x 24 x 24) in [0, 1]."""
        if self.images:
            b, n = states.shape[:2]
            objects = self.encoder(states.reshape(b * n, 3, 24, 24)).view(b, n, -1)
        else:
            objects = states
        return Features(objects, entity_features(objects, self.num_entities))

    # Heads, with the C++ PlannerNet's signatures.
    def preimage_logits(self, f, focus):
        return self.preimage(f.objects, focus)  # (B x E x P x 3)

    def reachable_logits(self, f, focus):
        return self.reachable(f.objects, f.entities, focus)  # (B x 2)

    def subgoal_logits(self, f, goal):
        return self.subgoal(f.objects, goal)  # (B x E x P x 3)

    def focus_logits(self, f, goal):
        return self.focus(f.objects, goal)  # (B x E x P x 3)

    def satisfied_logits(self, f, entity, symbols):
        """entity (B) int64, symbols (B x 2P) [value, mask] -> (B x 2)."""
        return self.satisfied(gather_rows(f.entities, entity), symbols)

    def dependency_logits(self, f, src, tgt, symbols):
        """src, tgt (B) int64, symbols (B x 4P) [value_src, mask_src, value_tgt, mask_tgt]."""
        pair = torch.cat([gather_rows(f.entities, src), gather_rows(f.entities, tgt)], 1)
        return self.dependency(pair, symbols)

    def forward(self, batch):
        """The training forward (teacher forcing): batch is a dict with "states" and, by kind,
        "goal", "focus" (B x E x P x 3), "sat_entity", "sat_symbols", "dep_src", "dep_tgt",
        "dep_symbols". Returns a dict of logits per head."""
        f = self.encode(batch["states"])
        out = {}
        for h in self.heads:
            if h == "preimage":
                out[h] = self.preimage_logits(f, batch["focus"])
            elif h == "reachable":
                out[h] = self.reachable_logits(f, batch["focus"])
            elif h == "subgoal":
                out[h] = self.subgoal_logits(f, batch["goal" if self.config["kind"] == "e2e"
                                                        else "focus"])
            elif h == "focus":
                out[h] = self.focus_logits(f, batch["goal"])
            elif h == "satisfied":
                out[h] = self.satisfied_logits(f, batch["sat_entity"], batch["sat_symbols"])
            else:
                out[h] = self.dependency_logits(f, batch["dep_src"], batch["dep_tgt"],
                                                batch["dep_symbols"])
        return out


class RPN(PlannerNet):
    """RPN: preimage, reachable, satisfied, dependency."""
    kind = "rpn"


class SSOnly(PlannerNet):
    """SS-only: subgoal (from the focus), satisfied, dependency."""
    kind = "ss-only"


class RPOnly(PlannerNet):
    """RP-only: focus (from the goal), preimage, pooled reachable."""
    kind = "rp-only"


class E2E(PlannerNet):
    """E2E: subgoal from the full goal."""
    kind = "e2e"


_CLASSES = {"rpn": RPN, "ss-only": SSOnly, "rp-only": RPOnly, "e2e": E2E}


def make_model(config):
    """A freshly initialised network of the config's kind."""
    return _CLASSES[config["kind"]](config)


def states_from_observations(obs):
    """uint8 observations as the env and datasets give them -> network input: grid (B x N x D)
    0/1 -> float; kitchen (B x N x 24 x 24 x 3) RGB -> (B x N x 3 x 24 x 24) in [0, 1]."""
    t = torch.as_tensor(obs)
    if t.dim() == 5:
        return t.permute(0, 1, 4, 2, 3).float().div(255.0).contiguous()
    return t.float()


def goal_one_hot(classes):
    """(B x E x P) classes {0 False, 1 True, 2 Null} -> (B x E x P x 3) float one-hot."""
    return F.one_hot(torch.as_tensor(classes).long(), 3).float()


def atom_symbols(values, predicates, num_predicates):
    """Satisfied symbols (B x 2P): [value one-hot over P, mask one-hot over P] of atoms."""
    b = len(values)
    out = torch.zeros(b, 2 * num_predicates)
    idx = torch.arange(b)
    p = torch.as_tensor(predicates).long()
    out[idx, p] = torch.as_tensor(values).float()
    out[idx, num_predicates + p] = 1.0
    return out


def content_checksum(metadata, state_dict, optimizer=None):
    """The checksum a checkpoint stores: SHA-256 over a tag, the metadata string and every tensor
    (parameters, then Adam's step and moments when present), each tensor as name, rank, dims and
    its float32 little-endian bytes, strings and byte runs prefixed by their u64 length; the
    bytes of the C++ writer (src/rpn/models/checkpoint.cc)."""
    h = hashlib.sha256()

    def u64(v):
        h.update(struct.pack("<Q", v & 0xFFFFFFFFFFFFFFFF))

    def blob(b):
        u64(len(b))
        h.update(b)

    def tensors(d):
        u64(len(d))
        for name in sorted(d):
            t = d[name].detach().to("cpu").contiguous()
            if t.dtype != torch.float32:
                raise ValueError(f"tensor '{name}' is not float32")
            blob(name.encode())
            u64(t.dim())
            for n in t.shape:
                u64(n)
            blob(t.numpy().astype("<f4", copy=False).tobytes())

    blob(b"rpn-checkpoint/2")
    blob(metadata.encode())
    tensors(state_dict)
    u64(1 if optimizer is not None else 0)
    if optimizer is not None:
        u64(int(optimizer["step"]))
        tensors(optimizer["exp_avg"])
        tensors(optimizer["exp_avg_sq"])
    return "sha256:" + h.hexdigest()


def load(path, map_location="cpu"):
    """The network of an rpn checkpoint with its weights, in eval mode. model.metadata holds
    the checkpoint's metadata (model config, training config, hashes, epoch); the optimizer
    state (resume files only) is model.optimizer_state. A corrupt file (checksum mismatch), NaN
    or infinite weights raise ValueError; a version-1 file (no checksum) loads with a warning."""
    try:
        root = torch.load(str(path), map_location=map_location, weights_only=True)
    except (FileNotFoundError, PermissionError, IsADirectoryError):
        raise
    except Exception as e:  # the unpickler and zip reader raise many kinds on corrupt bytes
        raise ValueError(f"checkpoint {path}: not a readable checkpoint (corrupt or truncated "
                         f"file)") from e
    if not isinstance(root, dict) or root.get("format") != CHECKPOINT_FORMAT:
        raise ValueError(f"checkpoint {path}: not an rpn checkpoint (missing format tag)")
    version = root.get("version")
    if not isinstance(version, int) or not (
            OLDEST_CHECKPOINT_VERSION <= version <= CHECKPOINT_VERSION):
        raise ValueError(f"checkpoint {path}: unsupported checkpoint version (this module reads "
                         f"{OLDEST_CHECKPOINT_VERSION} to {CHECKPOINT_VERSION})")
    metadata, state = root.get("metadata"), root.get("state_dict")
    optimizer = root.get("optimizer")
    if not isinstance(metadata, str) or not isinstance(state, dict):
        raise ValueError(f"checkpoint {path}: no metadata or state_dict")
    if version >= 2:
        try:
            want = content_checksum(metadata, state, optimizer)
        except (ValueError, KeyError, TypeError, AttributeError) as e:
            raise ValueError(f"checkpoint {path}: {e}") from e
        if root.get("checksum") != want:
            raise ValueError(f"checkpoint {path}: checksum mismatch: the file is corrupt (its "
                             f"content differs from what was written)")
    else:
        print(f"rpn: warning: checkpoint {path} is version 1 and has no checksum: corruption "
              f"cannot be detected (re-save it to add one)", file=sys.stderr)
    groups = [("parameter", state)]
    if optimizer is not None:
        groups += [("exp_avg", optimizer["exp_avg"]), ("exp_avg_sq", optimizer["exp_avg_sq"])]
    for group, tensors in groups:
        for name, t in tensors.items():
            if not torch.isfinite(t).all():
                raise ValueError(f"checkpoint {path}: {group} '{name}' holds NaN or infinite "
                                 f"values")
    meta = json.loads(metadata)
    model = make_model(meta["model"])
    model.load_state_dict(state, strict=True)
    model.metadata = meta
    model.optimizer_state = optimizer
    return model.eval()


def save(model, path, metadata=None):
    """Writes `model` as an rpn checkpoint (the layout C++ writes: torch.save's zip with plain
    dicts), atomically. `metadata` defaults to model.metadata (a loaded checkpoint's) with
    the model config replaced by model.config; a fine-tuned model keeps its provenance fields
    and gains "extra": {"saved_by": "rpn.torch"}."""
    meta = copy.deepcopy(metadata if metadata is not None else getattr(model, "metadata", {}))
    meta["model"] = dict(model.config)
    meta.setdefault("train", {})
    meta.setdefault("data_sha256", "")
    meta.setdefault("val_sha256", "")
    meta.setdefault("git_revision", "")
    meta.setdefault("epoch", 0)
    meta.setdefault("extra", {})
    meta["extra"]["saved_by"] = "rpn.torch"
    state = {k: v.detach().to("cpu", torch.float32).clone().contiguous()
             for k, v in model.state_dict().items()}
    metadata = json.dumps(meta)
    root = {"format": CHECKPOINT_FORMAT, "version": CHECKPOINT_VERSION, "metadata": metadata,
            "checksum": content_checksum(metadata, state), "state_dict": state}
    path = str(path)
    fd, tmp = tempfile.mkstemp(prefix=".rpn-", suffix=".pt", dir=os.path.dirname(path) or ".")
    os.close(fd)
    try:
        torch.save(root, tmp)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise
