"""Parameters of the fusion detector: source reliabilities, domains, cascade and tracking."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

from peoplepose.detectors.humans import BodyBoxParams, body_limit
from peoplepose.detectors.params import param
from peoplepose.errors import ParameterError

SOURCE_NAMES = ("tabletop", "ppm", "hog", "face", "multimask")


@dataclass(frozen=True)
class FusionParams(BodyBoxParams):
    """Parameters of the fusion detector (defaults estimated on the real uc3m frames)."""

    sources: str = param("tabletop,ppm,hog,face", "base detectors fused (comma-separated)")
    use_multimask: bool = param(False, "also fuse the multimask wrapper when labels are present")
    rel_tabletop: float = param(0.8, "precision of a near, human-sized tabletop blob", 0, 1)
    rel_ppm: float = param(0.75, "precision of a ppm detection in its domain", 0.0, 1.0)
    rel_hog: float = param(0.7, "precision of a hog detection in its domain", 0.0, 1.0)
    rel_face: float = param(0.8, "precision of a face detection in its domain", 0.0, 1.0)
    rel_multimask: float = param(0.95, "precision of a multimask detection", 0.0, 1.0)
    veto_tabletop: float = param(0.4, "weight of tabletop's silence on a group (its recall)", 0, 1)
    veto_ppm: float = param(0.2, "weight of ppm's silence on a group", 0.0, 1.0)
    veto_hog: float = param(0.0, "weight of hog's silence where the whole body is in view", 0, 1)
    veto_face: float = param(0.0, "weight of face's silence where a face would be in range", 0, 1)
    veto_multimask: float = param(0.0, "weight of multimask's silence on a group", 0.0, 1.0)
    min_floor_frac: float = param(
        0.005,
        "floor fraction of the lower image the depth ones need: the level under desks"
        " (ground.py's min_level_frac, with the desk tops' orientation) or tf's floor hidden by"
        " furniture; a floor is fitted directly only on 5 % (min_inlier_frac)",
        0,
        1,
    )
    off_floor_weight: float = param(0.4, "weight of tabletop and ppm when no floor is found", 0, 1)
    off_floor_as_one: bool = param(
        True,
        "without a floor (off_floor_weight) tabletop and ppm count as one source on a group,"
        " the heavier: both judge the same depth blob without the floor that tells its"
        " height and shape, so their agreement is not independent evidence",
    )
    clamp_margin_m: float = param(
        0.25, "tabletop blobs this close to its depth clamp are cut", 0, 2
    )
    near_range_m: float = param(
        0.5, "nearest depth the sensor reads (Kinect v1, Xtion: about 0.5 m)", 0, 5
    )
    near_cut_m: float = param(
        0.05,
        "a depth blob whose nearest points are this close to near_range_m goes on nearer, unseen"
        " (cut by the sensor's range; depth noise there is a few mm)",
        0,
        1,
    )
    tabletop_near_m: float = param(
        3.5, "tabletop blobs are cut cleanly from the background up to this depth", 0, 20
    )
    low_camera_m: float = param(0.7, "a camera below this height looks up at people", 0, 5)
    low_camera_near_m: float = param(4.0, "tabletop_near_m of a camera below low_camera_m", 0, 20)
    far_weight: float = param(0.5, "weight of a tabletop blob beyond tabletop_near_m", 0, 1)
    shape_weight: float = param(0.5, "weight of a tabletop blob without a human box", 0, 1)
    min_width_m: float = body_limit(0.3, "narrowest human tabletop blob (shoulders)")
    max_thickness_m: float = body_limit(1.4, "thickest human tabletop blob (a stride, a lunge)")
    body_outline: bool = param(
        True, "weigh groups by their depth blobs' outline: a head above shoulders (shape.py)"
    )
    head_min_m: float = param(
        0.1, "narrowest head across the line of sight (breadth 0.13-0.16 m, less a sample)", 0, 1
    )
    head_max_m: float = param(
        0.2, "widest head across the line of sight (length 0.17-0.2 m, seen side-on)", 0, 1
    )
    shoulder_ratio: float = param(
        0.9, "shoulders at least this x the head wide (side-on: chest 0.2-0.28 m deep)", 0, 5
    )
    hidden_shoulders: bool = param(
        True,
        "a head-wide top at a person's height is a person's outline where something over a"
        " body's depth (0.3 m) nearer stands beside its shoulders: a person behind another",
    )
    side_cut_heads: bool = param(
        True,
        "a depth blob cut by the image side with a head in its height map (heads.py) has a"
        " person's outline: the side hides its shoulders' width (off: judged by the outline)",
    )
    pedestal_weight: float = param(
        0.5,
        "weight of a group whose whole depth blobs top out at a seated head's height"
        " (seated_top_max_m) or lower, wider than a head (head_max_m) at the top and narrower"
        " than trunk_ratio x the shoulders below them (the small robot; 1: off)",
        0,
        1,
    )
    side_cut_pedestals: bool = param(
        True,
        "pedestal_weight also judges depth blobs cut by the left or right side of the depth in"
        " view with their top in view: the side takes the same columns off every slice that"
        " reaches it, so a top slice still wider than any head has none, and a trunk with the"
        " arms beside it stays as wide as the shoulders (a robot's column does not)",
    )
    trunk_ratio: float = param(
        2 / 3,
        "a person's trunk 0.5-0.7 m under the top, with the arms beside it, is at least this x"
        " the shoulders wide (waist and arms 0.4 m under 0.45 m shoulders; side-on both are the"
        " chest's depth)",
        0,
        5,
    )
    flat_top_weight: float = param(
        1.0,
        "weight of a group whose tops are wider than a head (1: off; dark hair has no depth)",
        0,
        1,
    )
    flat_front_weight: float = param(
        0.0,
        "weight of a group whose depth blobs each have flat_front_frac of their points on one"
        " vertical plane and no head (a cupboard's face, a wall strip between people; 1: off)",
        0,
        1,
    )
    flat_front_frac: float = param(
        0.85,
        "share of a blob's points within the sensor's depth spread of one vertical plane that"
        " makes its front flat (a body's front has 0.2-0.3 m of relief: chest, head, arms)",
        0,
        1,
    )
    cut_head_fronts: bool = param(
        True,
        "a group whose person's outline is only on blobs cut by the top and a side of the"
        " depth in view is still judged by its front (flat_front_weight): that corner leaves a"
        " head-wide top on a wall strip or a cabinet's face, where a body's front keeps its"
        " relief (people cut at the top only, walking away, show a back as flat at 4-5 m)",
    )
    corner_fronts: bool = param(
        True,
        "a front counts as flat on two vertical planes at right angles too (corner_front_frac"
        " of the points): a cupboard turned from the camera, a room's corner, show two faces;"
        " a body has no edge that straight (its front and sides are rounded)",
    )
    corner_front_frac: float = param(
        0.9,
        "corner_fronts: share of a blob's points within the sensor's depth spread of one"
        " vertical plane or of a second at right angles that makes its front flat; two planes"
        " take in more of a rounded body than one (a body's slice at the side of the view, an"
        " arm beside the torso: 0.84-0.87 on tuning seeds; a box's two faces 0.95-0.99)",
        0,
        1,
    )
    one_shoulder_tabletop_blind: bool = param(
        True,
        "tabletop's silence does not count on a group whose ppm blob was accepted on a head"
        " and one shoulder, the other hidden by something nearer (ppm's hidden_shoulder):"
        " tabletop's blob of a body cut that way is too small to report, as at the image side",
    )
    wall_cut_tabletop_blind: bool = param(
        True,
        "tabletop's silence does not count on a group whose ppm blob was cut from a wall and"
        " accepted on its head-and-shoulders profile (ppm's cut_walls) with its top at a"
        " standing head's height (seated_top_max_m or more): a body standing a few cm before"
        " a wall 3-6 m away is nearer than it by less than the depth edges tabletop cuts at"
        " resolve there (the sensor's spread, walls.DEPTH_SPREAD_PER_M2 x z^2), so tabletop's"
        " blob there is the wall's (wallcut.py)",
    )
    pole_weight: float = param(
        0.0,
        "weight of a group whose depth blobs stand on a stem narrower than pole_max_m between"
        " 0.15 m over the floor and 0.8 m under their top (a coat stand, a plant; 1: off)",
        0,
        1,
    )
    pole_max_m: float = param(
        0.045,
        "widest stem of a pole: a person's narrowest, an ankle (0.06 m, 5th percentile), less"
        " the sample a width between pixel centres loses at 5 m (0.0095 m) and the spacing of a"
        " blob's sampled points (0.005 m); 0.04 (a sample either side) while a stem was one"
        " layer in ten, which a strip at a leg's edge narrows (pole_length_m 0)",
        0,
        1,
    )
    stem_mask_ends: bool = param(
        True,
        "a stem's row is clear of anything beside it when the first readings past the ends of"
        " the blob's mask row (not of its sampled points: one in every few pixels, so the next"
        " pixel past the last can be the blob's own) are farther than a body's depth",
    )
    pole_length_m: float = param(
        0.15,
        "a pole's stem is narrower than pole_max_m over this much of its height (its layers"
        " of 0.025 m, not one in ten of them): a coat stand's pole or a plant's stalk runs"
        " 0.4-0.65 m from its foot or pot to the coat or the leaves, where what a body shows"
        " as narrow there, a hand or a strip at the edge of its legs, spans less (0: the"
        " 10th percentile of the layers' widths)",
        0,
        1,
    )
    pole_measured_only: bool = param(
        True,
        "a group is a pole when every depth blob whose stem was measured (one or more) stands on"
        " one: a blob without one measured (tabletop's mask, eroded inside a thin stem's"
        " silhouette, never shows the background beside it; legs behind furniture) abstains",
    )
    side_cut_stems: bool = param(
        True,
        "pole_weight: a depth blob cut by the left or right side of the depth in view, its"
        " top in view, never stands on a pole's stem (with pole_measured_only it does not abstain"
        " either, so the group is no pole): the side can cut a leg to any sliver (one"
        " leg beyond it, the other cut lengthwise), so its narrowest layer is the cut's, not"
        " an ankle's; one cut by the top as well shows neither its width nor its height",
    )
    side_cut_shoulders: bool = param(
        True,
        "side_cut_stems holds only for a blob whose shoulders in view are narrower than the"
        " narrowest shoulders (min_width_m): one that shows that much of them has its hips,"
        " narrower and under them, in view, so a leg whose rows are clear of the side is whole"
        " and its stem is its own (a coat stand at the side under its coat)",
    )
    floating_m: float = param(
        0.5, "a ppm cluster whose lowest points are this high does not stand on the floor", 0, 3
    )
    face_max_depth_m: float = param(3.5, "face is in its domain up to this distance", 0.0, 20.0)
    face_to_body_m: float = param(0.6, "a face is this far above its body's centre", 0.0, 2.0)
    border_px: int = param(3, "a body box this close to the image edge is not whole", 0, 100)
    group_gate_m: float = param(0.5, "sources' detections closer than this are one person", 0, 5)
    min_confidence: float = param(0.5, "fused confidence a person needs to be reported", 0, 1)
    roi_margin_frac: float = param(0.2, "proposal box margin for hog and face, of its size", 0, 2)
    full_frame_every_n: int = param(
        10, "hog and face (with full_hog, full_face) also scan the whole frame every n-th", 0
    )
    roi_min_support: float = param(
        0.45, "depth support a proposal needs for hog and face (x far_weight when far)", 0, 1
    )
    roi_max_confidence: float = param(
        0.5, "proposals the depth alone gives this confidence skip hog and face", 0, 1.01
    )
    roi_hog_height_px: int = param(160, "proposal boxes are scaled to this height for hog", 128)
    roi_hog_min_score: float = param(
        1.25, "SVM score a HOG window on a proposal needs to confirm it", -10.0, 10.0
    )
    roi_face_px: int = param(30, "head regions are scaled so a face there is this wide", 20, 200)
    head_frac: float = param(0.4, "top fraction of a proposal box searched for its face", 0.1, 1)
    face_size_slack: float = param(1.6, "faces from 1/slack to slack x the expected size", 1, 5)
    hog_scale: float = param(1.05, "HOG pyramid step on a proposal crop", 1.01, 2.0)
    split_heads: bool = param(
        True, "tabletop and ppm split their blobs at the heads (people who touch)"
    )
    depth_step_px: int = param(2, "tabletop and ppm run on every n-th depth pixel", 1, 8)
    seated_heads: bool = param(
        True,
        "propose people seated at desks: depth blobs above desk_m topped by a seated head"
        " (seated.py); tabletop's and ppm's silence does not count on them (out of domain)",
    )
    rel_seated: float = param(0.75, "precision of a seated head over a desk", 0.0, 1.0)
    desk_m: float = param(
        0.8,
        "seated_heads: points above this form the blobs; desk tops are 0.72-0.76 m high"
        " (EN 527), a seated person's shoulders 1.0-1.1 m (anthropometry)",
        0.0,
        2.0,
    )
    seated_top_min_m: float = param(
        1.05,
        "seated_heads: lowest seated head top over the floor: sitting height 0.79-0.97 m"
        " (5th percentile women to 95th men) on a seat 0.40-0.51 m high (EN 1335), less a"
        " slouch",
        0.0,
        3.0,
    )
    seated_top_max_m: float = param(
        1.5, "seated_heads: highest seated head top (0.97 m sitting height on a 0.51 m seat)", 0, 3
    )
    standing_behind: bool = param(
        True,
        "seated_heads also proposes people standing behind desks: blobs above desk_m topping"
        " seated_top_max_m to max_height_m, a head over shoulders seated_shoulder_ratio wider,"
        " whose legs do not go on in view, hidden by something nearer (a desk's front panel, a"
        " chair, a monitor) or without depth; ppm finds such upper bodies too narrow and"
        " tabletop merges them with the desks",
    )
    standing_heads: bool = param(
        True,
        "standing_behind also proposes a standing head alone over something nearer: a top"
        " seated_top_max_m to max_height_m as wide as a head, open above, whose shoulders are"
        " out of view and whose bottom columns (HIDDEN_FRAC of them) end on something nearer"
        " or without depth (a person behind a cupboard or a sofa back, as the seated head over"
        " a monitor)",
    )
    seated_shoulder_ratio: float = param(
        1.2,
        "seated_heads: shoulders in view are at least this x the head wide (front: 0.35-0.45 m"
        " over a 0.15 m head; side-on: chest and arm 0.25-0.3 m over a 0.2 m head's length)",
        0,
        5,
    )
    seated_hidden_shoulder: bool = param(
        True,
        "seated_heads: a seated head's shoulders narrower than seated_shoulder_ratio x the"
        " head still count when something nearer or without depth cuts one side of them"
        " inside the head's breadth (a monitor's edge hides that shoulder) and the other"
        " reaches half that width from the head's centre (not on a standing body's top)",
    )
    seated_side_span: bool = param(
        True,
        "seated_heads: a blob cut by the left or right side of the view must span down the"
        " image (its camera-frame height, with the edges' loss) at least as far as a head's"
        " slice reaches below the top (0.15 m, brow to mouth): a shorter one shows the side's"
        " cut, not a head's width (the edge of a table or a shelf)",
    )
    top_cut_bodies: bool = param(
        True,
        "seated_heads: a blob cut by the top of the depth in view (not by a side) beyond"
        " tabletop's clamp (max_depth_m less clamp_margin_m: there neither tabletop nor ppm,"
        " which needs a head, sees a body whose head is out of view) is a person when it"
        " spans a body's upper part: its top over seated_top_min_m and at most max_height_m,"
        " as wide as a trunk side-on to a trunk with the arms at its sides (0.2-0.7 m, with"
        " the edges' loss), reaching down at least a head's slice (0.15 m), its readings no"
        " deeper than a trunk (0.3 m) and the sensor's spread: a walker 5-7 m away under a"
        " camera pitched down over the desks",
    )
    seated_far_heads: bool = param(
        True,
        "seated_heads: a layer of the head's slice needs as few pixels as a head's breadth"
        " (0.15 m, anthropometry) leaves in a row of the sub-sampled depth at the blob's range"
        " after the edges' loss, at least 2 (a width): beyond about 6 m (depth_step_px 2) a"
        " head is 2 samples wide, so with 3 its layers go unmeasured and far heads have no width",
    )
    seated_join_pieces: bool = param(
        True,
        "seated_heads: blobs whose boxes lie within a neck's length (0.15 m, and the erosion's"
        " 2 px) of each other and whose mean depths agree within a body's surface (0.15 m) and"
        " the sensor's noise there are judged as one, each piece alone when the joined blob"
        " fails or is cut by a side of the view: far off, the depth edges either side of a neck"
        " meet and cut the head from the shoulders",
    )
    standing_shoulder_ratio: float = param(
        1.0,
        "standing_behind: a standing body's shoulders in view are at least this x its head"
        " wide: side-on, a chest 0.2-0.28 m deep with the arm beside it is no narrower than"
        " the head's 0.17-0.2 m length (seated tops keep seated_shoulder_ratio)",
        0,
        5,
    )
    seated_min_area_m2: float = param(
        0.0075, "seated_heads: smallest blob, a quarter of a head seen from the front", 0.0, 1.0
    )
    seated_max_depth_m: float = param(
        8.0,
        "seated_heads: farthest head, the sensor's farthest reading (Kinect v1, Xtion: about"
        " 8 m); the test is of widths across the line of sight (a 0.15 m head is 5 samples at"
        " 8 m and depth_step_px 2) and of heights, which the depth noise along the ray"
        " (1.4e-3 z^2 m, Khoshelham and Elberink 2012: 0.09 m at 8 m) moves by the ray's"
        " slope only, against a background metres behind",
        0.0,
        20.0,
    )
    side_slices: bool = param(
        True,
        "propose people cut by a side of the view, head and torso beyond it: depth blobs under"
        " tabletop's min_blob_px at the side, gathered over the floor (sides.py); tabletop's"
        " and ppm's silence does not count on them (out of domain)",
    )
    rel_side: float = param(0.75, "precision of a body's slice at a side of the view", 0.0, 1.0)
    side_near_cut: bool = param(
        True,
        "a side slice whose nearest points reach the sensor's nearest reading (near_range_m +"
        " near_cut_m) is out of domain, as tabletop's and ppm's blobs are: it goes on nearer,"
        " unseen (a sofa's arm or a table by the camera), so neither its size nor its shape"
        " is known",
    )
    side_reach_m: float = param(
        0.5,
        "side_slices: pieces of one slice are this close over the floor: a body's width at"
        " the shoulders and arms, 0.4-0.5 m (anthropometry)",
        0.0,
        2.0,
    )
    side_top_min_m: float = param(
        1.0,
        "side_slices: lowest top of a slice over the floor: a hanging arm's top is the"
        " shoulder, 0.8 of the stature (1.2 m for a 1.5 m adult), less the depth edges' loss",
        0.0,
        3.0,
    )
    side_leg_top_m: float = param(
        0.45,
        "side_slices: a slice under side_top_min_m is a leg alone when it reaches this high, a"
        " knee's height (0.28 of the stature: 0.42 m at 1.5 m)",
        0.0,
        3.0,
    )
    side_foot_m: float = param(
        0.15,
        "side_slices: a leg alone goes down to a foot this close to the floor (its lowest"
        " point: floor_margin_m and a shoe, 0.1 m; a chair's seat stands higher, on legs the"
        " depth edges lose)",
        0.0,
        1.0,
    )
    side_gate_m: float = param(
        0.25,
        "side_slices: a slice this close over the floor to a tabletop or ppm detection is a"
        " piece of that body: half a body's width (0.2-0.25 m)",
        0.0,
        2.0,
    )
    side_flat_faces: bool = param(
        True,
        "side_slices: a slice topping side_top_min_m (a shoulder's height) with"
        " flat_front_frac of its points within the sensor's depth spread of one vertical plane"
        " is a cupboard's face or a wall strip cut by the side: a body's slice that high holds"
        " an arm beside a cut torso, with a body's relief; judged only where the sensor's"
        " spread is under an arm's thickness (0.08 m: within 3.5 m; flatsides.py)",
    )
    side_surface_edges: bool = param(
        True,
        "side_slices: a slice whose inner end (away from the side of the view it is cut by)"
        " has, on more than half its rows, the depth a few pixels past it within the sensor's"
        " spread (walls.DEPTH_SPREAD_PER_M2 x z^2) of its own is a piece of a wall, the floor"
        " or a face that noisy depth edges cut out at the side: a body's slice ends at its"
        " silhouette, with the background or a neighbour behind it (flatsides.py)",
    )
    side_ppm: bool = param(
        True,
        "tabletop's silence does not count on a ppm cluster cut by a side of the view: a body"
        " cut by the side leaves tabletop a blob under its min_blob_px (sides.py)",
    )
    side_far_slices: bool = param(
        True,
        "side_slices: a slice beyond tabletop_near_m keeps its weight (far_weight is for"
        " tabletop's blobs, which far off can take in what stands behind them; a slice is"
        " gathered from pieces under min_blob_px, each cut at the depth edges, standing on"
        " the floor with a shoulder's top: the sensor's noise there, 1.5e-3 z^2 m, 0.03 m"
        " at 4.5 m, moves none of that)",
    )
    side_ppm_stride: bool = param(
        True,
        "side_ppm: a ppm slice is a body's by its width across the line of sight (a limb to"
        " half a body, LIMB_M-SLICE_M); along it a walker's slice is as thick as a stride"
        " (legs apart, 0.5-0.8 m: up to max_thickness_m), not only a chest's depth",
    )
    desk_merges: bool = param(
        True,
        "a tabletop blob whose mask holds a seated head more than group_gate_m from its"
        " centre is a desk merged with the person seated behind it: the head stands for that"
        " person, the blob (centred on the desk) for nobody (pieces.py)",
    )
    ppm_body_cuts: bool = param(
        True,
        "its ppm keeps ppm's body cuts (cut_walls, border_width, side_on_width_m: people cut"
        " from walls, bodies seen side-on or cut by the image side); False: the paper's ppm",
    )
    floor_from_tf: bool = param(
        True,
        "the floor from the recording's tf (the camera's pose chained to base_footprint, odom,"
        " map or base_link) where it has one, for fusion and its tabletop and ppm; off: fitted",
    )
    # the whole-frame passes found nobody the proposals' regions missed on tuning seeds 0-29
    # and uc3m (hog's added two false alarms) and cost most of a still's RGB time
    full_hog: bool = param(
        False, "hog also scans the whole frame every full_frame_every_n-th frame (off: regions)"
    )
    full_face: bool = param(
        False, "face also scans the whole frame every full_frame_every_n-th frame (off: regions)"
    )
    full_hog_resize: float = param(0.5, "image resize of the whole-frame hog pass", 0.1, 2.0)
    full_hog_scale: float = param(1.15, "HOG pyramid step of the whole-frame hog pass", 1.01, 2)
    full_hog_exact: bool = param(
        False, "whole-frame hog pyramid with the bit-exact bilinear (False: the SIMD one)"
    )
    full_face_width_px: int = param(320, "image width of the whole-frame face pass", 32, 4096)
    track_gate_m: float = param(0.6, "a person moves less than this between frames", 0.0, 5.0)
    confirm_hits: int = param(3, "hits that confirm a track", 1, 100)
    timeout_s: float = param(1.0, "a track unseen this long is dropped", 0.0, 60.0)
    track_decay_frac: float = param(0.8, "a coasting track's confidence factor per frame", 0, 1)
    track_hold_frac: float = param(
        0.95, "a track's confidence factor per frame while a weaker detection still sees it", 0, 1
    )
    coast_depth_m: float = param(0.35, "depth at a coasting track must be this close to it", 0, 5)
    nominal_dt_s: float = param(1 / 30, "frame interval when the stamps do not advance", 0.001, 10)

    def __post_init__(self) -> None:
        """Check the fields and that every source is a known detector."""
        super().__post_init__()
        self.source_list()

    def source_list(self) -> tuple[str, ...]:
        """The fused base detectors, in cascade order (depth ones first)."""
        return _source_list(self.sources, self.use_multimask)

    def reliability(self, source: str) -> float:
        """Precision of ``source`` in its domain."""
        value: float = getattr(self, f"rel_{source}")
        return value

    def veto(self, source: str) -> float:
        """Weight of ``source``'s silence on a group it could have seen."""
        value: float = getattr(self, f"veto_{source}")
        return value


@cache
def _source_list(sources: str, use_multimask: bool) -> tuple[str, ...]:
    """The detectors named in ``sources`` (and multimask with ``use_multimask``), in cascade
    order; parsed once per text (fusion asks for every group of every frame)."""
    names = [n.strip() for n in sources.split(",") if n.strip()]
    unknown = sorted(set(names) - set(SOURCE_NAMES))
    if unknown:
        msg = f"sources: unknown detector(s) {unknown}, valid: {', '.join(SOURCE_NAMES)}"
        raise ParameterError(msg)
    if use_multimask and "multimask" not in names:
        names.append("multimask")
    return tuple(n for n in SOURCE_NAMES if n in names)
