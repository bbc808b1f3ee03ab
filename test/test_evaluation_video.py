"""Demo video: annotation draws where it should; MP4 and GIF files come out readable."""
import cv2
import numpy as np

from visual_servoing_tesse.evaluation.video import (BOX_RGB, LINE_RGB, TARGET_RGB, VideoSink,
                                                    annotate)


def test_annotate_draws_box_line_and_target():
    img = np.full((240, 320, 3), 128, np.uint8)
    out = annotate(img, box=(50, 60, 100, 120), line=(-8.0, 1500.0), target_px=(250, 40),
                   text=["hello"])
    assert (img == 128).all(), "input must not be modified"
    assert tuple(out[60, 75]) == BOX_RGB and tuple(out[90, 50]) == BOX_RGB
    # the near-vertical line y = -8 x + 1500 crosses row 200 at x = 162.5
    row = out[200]
    assert (np.abs(row.astype(int) - LINE_RGB).sum(axis=1) < 60)[158:168].any()
    assert tuple(out[40, 250]) == TARGET_RGB
    # a horizontal line, NaN inputs are ignored
    annotate(img, line=(0.0, 100.0))
    same = annotate(img, line=(float("nan"), 1.0), target_px=(float("nan"), 0.0))
    assert (same == 128).all()


def test_video_files(tmp_path):
    sink = VideoSink(fps=10)
    for i in range(12):
        sink.add(np.full((120, 160, 3), 20 * i, np.uint8))
    mp4 = sink.write_mp4(str(tmp_path / "v.mp4"))
    cap = cv2.VideoCapture(mp4)
    n = 0
    while cap.read()[0]:
        n += 1
    assert n == 12
    gif = sink.write_gif(str(tmp_path / "v.gif"), width=80, every=3)
    with open(gif, "rb") as handle:
        assert handle.read(6) in (b"GIF89a", b"GIF87a")
