"""core.io.export: the files a renderer reads hold the labels, the frame and the portals' faces."""

import json
import subprocess
import sys

import numpy as np
import pytest

import core
from core.render.portals import PortalData
from core.scenes.samples import sample_scene


@pytest.fixture(scope="module")
def extraction():
    s = sample_scene("ajar_door", table=False)
    return core.extract(s.vertices, s.triangles, core.Settings(resolution=64))


def test_export_round_trips_the_labels_frame_and_faces(extraction, tmp_path):
    paths = core.io.export(extraction, tmp_path / "out")
    graph = json.loads(open(paths["json"], encoding="utf-8").read())
    assert graph["schema"] == "openportals.region-graph"
    a = core.io.read_export(tmp_path / "out")
    assert np.array_equal(a["labels"], extraction.labels)
    assert np.allclose(a["origin"], extraction.grid.origin) and a["voxel_size"] == extraction.grid.voxel_size
    assert len(a["portal_regions"]) == len(extraction.portals) == len(graph["portals"])
    assert len(a["portal_faces"]) == sum(p.face_count for p in extraction.portals) > 0
    assert PortalData.from_directory(tmp_path / "out").faces.tolist() == PortalData.from_extraction(extraction).faces.tolist()


def test_every_exported_face_parts_two_voxels_of_its_portals_regions(extraction, tmp_path):
    core.io.export(extraction, tmp_path)
    a = core.io.read_export(tmp_path)
    f, lab = a["portal_faces"], a["labels"]
    ijk = f[:, :3]
    nb = ijk + np.eye(3, dtype=int)[f[:, 3]]
    pair = np.sort(np.stack([lab[tuple(ijk.T)], lab[tuple(nb.T)]], axis=1), axis=1)
    assert np.array_equal(pair, a["portal_regions"][a["portal_face_portal"]])


def test_a_missing_or_foreign_export_is_refused(tmp_path):
    with pytest.raises(FileNotFoundError, match="no OpenPortals export"):
        core.io.read_export(tmp_path)
    np.savez(tmp_path / "portals.npz", labels=np.zeros((2, 2, 2)))
    with pytest.raises(ValueError, match="missing"):
        core.io.read_export(tmp_path)


def test_the_route_samples_the_portals_toward_the_light(extraction):
    s = sample_scene("ajar_door", table=False)
    d = PortalData.from_extraction(extraction)
    main, back = d.region_at([s.camera])[0], d.region_at([s.light])[0]
    assert main and back and main != back and d.emitter_regions([s.light]) == {back}
    t = d.tables({back}, alpha=0.5)
    assert t["alpha"][back] == 0 and t["alpha"][main] == 0.5
    faces = t["entry_face"][t["offset"][main]:t["offset"][main] + t["count"][main]]
    assert len(faces) > 0
    assert all(back in d.portal_regions[d.face_portal[i]] for i in faces)


def test_import_core_does_not_import_mitsuba():
    code = "import sys, core, core.render, core.render.portals; assert 'mitsuba' not in sys.modules; print('ok')"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "ok"
