"""The skeleton's table says each joint's kind; the fit's shape is derived from it."""

from arms_animation.core import refine, skeleton
from arms_animation.core.skeleton import CHILDREN, CLUSTERS, DEGREES, KINDS, LIMBS, NODES, kind


def test_each_kind_sits_where_the_tree_puts_it():
    assert kind("back") == "root" and KINDS.count("root") == 1
    for node in NODES:
        assert (kind(node) == "leaf") == (not CHILDREN[node]), node
    for hinge in skeleton.of_kind("hinge"):
        assert kind(skeleton.PARENTS[NODES.index(hinge)]) == "ball"


def test_the_refinement_solves_for_the_degrees_of_freedom_of_the_table():
    # root: translation and turn; six turning joints in all; four hinges
    assert refine.UNKNOWNS == sum(DEGREES[k] for k in KINDS) == 25
    assert len(refine.BALLS) == 6 and len(refine.HINGES) == 4


def test_limbs_and_clusters_come_from_the_table():
    assert set(LIMBS) == {(f"{s}_{a}", f"{s}_{b}", f"{s}_{c}") for s in ("left", "right")
                          for a, b, c in (("hip", "knee", "ankle"),
                                          ("shoulder", "elbow", "wrist"))}
    assert CLUSTERS == {"back": ("neck", "left_hip", "right_hip"),
                        "neck": ("head", "left_shoulder", "right_shoulder")}
