# One cone detection in a segmentation image (cone_detector -> homography_node), alongside
# /relative_cone_px: what the close-range estimate needs when the hood hides the cone's base.
# Pixels: u right, v down, integers at pixel centres; the box is inclusive pixel indices.
Header header          # the image's header (stamp and frame_id)
uint32 image_width     # [px] of the image the cone was found in
uint32 image_height    # [px]
int32 u_min            # [px] box, inclusive
int32 v_min
int32 u_max
int32 v_max
float32 bottom_u       # [px] bottom centre of the box (= /relative_cone_px)
float32 bottom_v
float32 centroid_u     # [px] mean of the blob's pixels
float32 centroid_v
uint32 area_px         # [px] blob pixels
bool touches_bottom    # lower edge on the hood or the image bottom: the base is hidden
bool touches_left      # box edge on the image border
bool touches_right
bool touches_top
