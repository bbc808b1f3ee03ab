"""Pinhole camera, extrinsics, ground-plane homography and close-range cone estimates."""
