"""The course's own files where the skeleton has them (issue #23): scripts/course_files.py
copies the full label mapping to the package root (checked: 178 rows, integer RGBA, no
header), every node's default label table is then that file (else the project's own), and
label lookups and the channel-order check work with both tables. Tests that need the
course's files skip with a reason when ../shared is absent (conftest.shared_dir)."""
import os

import numpy as np
import pytest

from visual_servoing_tesse import labels as labels_mod
from visual_servoing_tesse.labels import (COURSE_CSV_NAME, DEFAULT_CSV, LabelError, LabelMap,
                                          check_course_csv, default_csv, load_labels)
from visual_servoing_tesse.readiness import channel_order

from script_helpers import load_script


def course_files():
    return load_script("course_files")


def course_csv(shared_dir):
    return os.path.join(shared_dir, "reference", COURSE_CSV_NAME)


def test_the_script_copies_the_course_mapping_to_the_package_root(shared_dir, tmp_path):
    lines = course_files().install(shared_dir, root=str(tmp_path))
    dest = tmp_path / COURSE_CSV_NAME
    assert dest.read_bytes() == open(course_csv(shared_dir), "rb").read()
    assert "178 rows" in lines[0]
    assert len(LabelMap.from_csv(str(dest)).labels()) > 100


def test_the_script_copies_the_course_datasets_on_request(shared_dir, tmp_path):
    (tmp_path / "computer_vision").mkdir()
    course_files().install(shared_dir, root=str(tmp_path), datasets=True)
    for name in ("test_images_cone", "test_images_citgo", "test_images_localization"):
        assert (tmp_path / "computer_vision" / name).is_dir(), name


def test_the_script_refuses_what_is_not_the_course_mapping(tmp_path, capsys):
    src = tmp_path / "src"
    src.mkdir()
    assert course_files().main(["--from", str(src)]) == 2
    assert "no tesse_windridge_city_scene_segmentation_mapping.csv" in capsys.readouterr().err
    (src / COURSE_CSV_NAME).write_text("model,194,253,94,255\n")     # 1 row of 178
    assert course_files().main(["--from", str(src)]) == 2
    assert "1 rows, the course's mapping has 178" in capsys.readouterr().err


@pytest.mark.parametrize("text,needle", [
    ("label,r,g,b,a\n" + "model,194,253,94,255\n" * 178, "not integers"),   # a header
    ("model,194,253,94\n" * 178, "expected 'label,r,g,b,a'"),
    ("model,194,253,94.5,255\n" * 178, "not integers"),
    ("model,194,253,94,255\n" * 177, "177 rows"),
])
def test_check_course_csv(tmp_path, text, needle):
    path = tmp_path / COURSE_CSV_NAME
    path.write_text(text)
    with pytest.raises(LabelError, match=needle):
        check_course_csv(str(path))


def test_the_default_table_is_the_course_mapping_when_present(tmp_path, monkeypatch):
    there = tmp_path / COURSE_CSV_NAME
    monkeypatch.setattr(labels_mod, "COURSE_CSV", str(there))
    assert default_csv() == DEFAULT_CSV                 # absent: the project's own
    assert load_labels().source == DEFAULT_CSV
    there.write_text(open(DEFAULT_CSV).read() + "NM_Asphalt_No_Lines_2,1,2,3,255\n")
    assert default_csv() == str(there)
    assert load_labels().source == str(there)
    assert "NM_Asphalt_No_Lines_2" in load_labels()
    assert load_labels("").source == str(there)         # the launch files' csv_path ""


def tables(shared_dir=None):
    out = [load_labels(DEFAULT_CSV)]
    if shared_dir is not None:
        out.append(LabelMap.from_csv(course_csv(shared_dir)))
    return out


@pytest.mark.parametrize("course", [False, True], ids=["project", "course"])
def test_lookups_and_channel_order_with_either_table(course, request):
    table = tables(request.getfixturevalue("shared_dir") if course else None)[-1]
    # the labels every node looks up
    assert table.rgb("model") == (194, 253, 94)
    assert table.rgb("Decal_Road_Border_left(Clone)") == (22, 20, 182)
    assert table.rgb("body") == (222, 210, 168)
    palette = np.array([table.rgb(n) for n in table.labels()], dtype=np.uint8)
    # a seg frame of the lab's colors (road, hood, cone, lane, sky), rgb8 as TESSE sends it
    img = np.zeros((48, 64, 3), np.uint8)
    img[:12] = (255, 255, 255)
    img[12:30] = (151, 90, 180)
    img[30:36, 20:44] = (22, 20, 182)
    img[22:30, 30:36] = (194, 253, 94)
    img[36:] = (222, 210, 168)
    assert channel_order(img, palette, stride=1).verdict() == "declared"
    assert channel_order(img[:, :, ::-1], palette, stride=1).verdict() == "swapped"


def test_the_course_table_knows_the_colors_the_project_table_does_not(shared_dir):
    ours, course = tables(shared_dir)
    assert len(course.labels()) > 3 * len(ours.labels())
    for name in ours.labels():
        assert course.rgb(name) == ours.rgb(name), name
    # the scene's other labels (REFERENCE.md: the seg cam's dominant colors)
    assert course.rgb("Cliff_5x14_V04_LOD1") == (69, 100, 42)
    assert "Cliff_5x14_V04_LOD1" not in ours
