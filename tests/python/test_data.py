"""Datasets through the C++ reader, checked against h5py reading the same file."""

import h5py
import numpy as np

import rpn


def test_reader_arrays_equal_the_hdf5_file(grid_data):
    data, _ = grid_data
    ds = rpn.read_dataset(data)
    assert ds.info["task"] == "doorkey-d2" and ds.num_episodes == 20
    with h5py.File(data, "r") as f:
        names = []
        f.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None)
        for name in names:
            key = name
            if key not in ds.arrays:
                continue
            got = ds.arrays[key]
            want = f[name][()]
            assert np.array_equal(got.reshape(want.shape), want), name
        assert ds.info["num_entities"] == int(f.attrs["E"])
    assert not ds.arrays["steps/observation"].flags["WRITEABLE"]


def test_episodes_iterate_with_labels(grid_data):
    data, _ = grid_data
    ds = rpn.read_dataset(data)
    eps = list(ds)
    assert len(eps) == ds.num_episodes
    assert sum(len(ep["steps"]["action"]) for ep in eps) == ds.num_steps
    ep = eps[0]
    assert isinstance(ep["goal"], rpn.Goal) and len(ep["goal"]) == len(ep["goal_atoms"])
    assert ep["steps"]["action"][-1] == ds.info["done_action"]
    lab = ep["labels"][0]
    assert lab["goal"].shape[1:] == (ds.info["num_entities"], ds.info["num_predicates"])
    assert lab["satisfied"].shape[1] == 3 + 2 * ds.info["num_predicates"]


def test_reader_errors_name_the_file(workdir):
    bad = workdir / "bad.h5"
    bad.write_bytes(b"not hdf5")
    try:
        rpn.read_dataset(bad)
    except rpn.Error as e:
        assert str(bad) in str(e)
    else:
        raise AssertionError("no error")


def test_files_describe_themselves(grid_data, workdir):
    """Entity and predicate names, label columns, units and the observation layout as HDF5
    attributes; a file without them (older) still reads."""
    import json
    import shutil
    data, _ = grid_data
    ds = rpn.read_dataset(data)
    d = rpn.domain("doorkey")
    assert ds.info["entity_names"] == d.entities
    assert ds.info["predicate_names"] == d.predicates
    with h5py.File(data, "r") as f:
        assert [x.decode() for x in f.attrs["entity_names"]] == d.entities
        layout = json.loads(f.attrs["layout"])
        assert layout == ds.layout
        sat = layout["labels/satisfied"]["columns"]
        assert len(sat) == f["labels/satisfied"].shape[1]
        assert sat[2] == f"value[{d.predicates[0]}]" and sat[-1] == "label"
        dep = layout["labels/dependency"]["columns"]
        assert len(dep) == f["labels/dependency"].shape[1]
        assert layout["steps/observation"]["axes"] == ["step", "object", "feature"]
        assert layout["extras/grid_state"]["columns"] == ["object_type", "colour", "state"]
    # A file written before: no name or layout attributes, no names in generator_config.
    old = workdir / "old.h5"
    shutil.copy(data, old)
    with h5py.File(old, "r+") as f:
        for k in ("entity_names", "predicate_names", "layout"):
            del f.attrs[k]
        config = json.loads(f.attrs["generator_config"])
        del config["entity_names"], config["predicate_names"]
        f.attrs.create("generator_config", np.bytes_(json.dumps(config)))
    o = rpn.read_dataset(old)
    assert o.info["entity_names"] == [] and o.content_hash() == ds.content_hash()
    assert o.layout["labels/satisfied"]["columns"][2] == "value[p0]"


def test_kitchen_files_name_units_and_the_crop_layout(kitchen_checkpoint, workdir):
    import json
    with h5py.File(workdir / "k.h5", "r") as f:
        layout = json.loads(f.attrs["layout"])
        assert layout["extras/poses"]["units"][:3] == ["m", "m", "m"]
        assert layout["extras/poses"]["columns"] == ["x", "y", "z", "qx", "qy", "qz", "qw"]
        assert layout["extras/boxes"]["units"] == "px"
        assert layout["observation"]["stored_as"] == "crops/pixels[steps/crop_index[step]]"
        assert len(f.attrs["entity_names"]) == f.attrs["E"]
    ds = rpn.read_dataset(workdir / "k.h5")
    assert ds.info["entity_names"] == ds.domain.entities
