"""Segmentation mapping CSV -> colors: the project's file, the course's file, bad files."""
import os

import pytest

from visual_servoing_tesse.labels import DEFAULT_CSV, LabelError, LabelMap, default_csv, load_labels


def test_project_mapping_has_what_the_sim_renders():
    assert load_labels().source == default_csv()    # the course's when at the package root
    labels = load_labels(DEFAULT_CSV)
    assert labels.source == DEFAULT_CSV
    assert labels.rgb("model") == (194, 253, 94)
    assert labels.rgb("Guard") == (184, 249, 72)
    assert labels.rgb("sidewalk_roundabout_X") == (189, 233, 83)
    assert labels.rgb("Decal_Road_Border_left(Clone)") == (22, 20, 182)
    assert labels.rgb("Asphalt_Lines_ER_OX_Sidewalks_v2") == (13, 18, 230)
    assert labels.rgb("body") == (222, 210, 168)
    assert labels.bgr("model") == (94, 253, 194)


def test_project_colors_agree_with_the_course_file(shared_dir):
    course = LabelMap.from_csv(os.path.join(
        shared_dir, "reference", "tesse_windridge_city_scene_segmentation_mapping.csv"))
    ours = load_labels(DEFAULT_CSV)
    assert len(course.labels()) > 100
    for name in ours.labels():
        assert course.rgb(name) == ours.rgb(name), name


def test_unknown_label_names_the_file():
    with pytest.raises(LabelError, match=r"label 'cone' is not in the mapping .*tesse_labels.csv"):
        load_labels(DEFAULT_CSV).rgb("cone")


@pytest.mark.parametrize("text,needle", [
    ("model,194,253\n", "expected 'label,r,g,b,a'"),
    ("model,194,x,94,255\n", "not integers"),
    ("model,194,300,94,255\n", "out of 0..255"),
    ("\n\n", "has no rows"),
])
def test_malformed_files(tmp_path, text, needle):
    path = tmp_path / "map.csv"
    path.write_text(text)
    with pytest.raises(LabelError, match=needle):
        LabelMap.from_csv(str(path))


def test_missing_file():
    with pytest.raises(LabelError, match="not found"):
        LabelMap.from_csv("/nonexistent/map.csv")


def test_repeated_label_keeps_first(tmp_path):
    path = tmp_path / "map.csv"
    path.write_text("a,1,2,3,255\na,1,2,3,255\nb,4,5,6,255\n")
    labels = LabelMap.from_csv(str(path))
    assert labels.labels() == ["a", "b"] and "a" in labels and labels.rgb("b") == (4, 5, 6)


@pytest.mark.parametrize("data,needle", [
    (b"model,194,253,94,255\n\x00\x00\x01garbage\n", r"map.csv'?(:2: expected| is unreadable)"),
    (b"\xff\xfe\x00m\x00o\x00d\x00e\x00l", "unreadable"),                  # UTF-16, not text
])
def test_binary_files_name_the_file(tmp_path, data, needle):
    path = tmp_path / "map.csv"
    path.write_bytes(data)
    with pytest.raises(LabelError, match=needle) as info:
        LabelMap.from_csv(str(path))
    assert str(path) in str(info.value)


def test_byte_order_mark_is_ignored(tmp_path):
    path = tmp_path / "map.csv"
    path.write_bytes(b"\xef\xbb\xbfmodel,194,253,94,255\n")
    assert LabelMap.from_csv(str(path)).rgb("model") == (194, 253, 94)


def test_directory_is_not_a_mapping(tmp_path):
    with pytest.raises(LabelError, match="not found"):
        LabelMap.from_csv(str(tmp_path))
