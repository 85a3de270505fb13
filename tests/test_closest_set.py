"""The closest known marker set of a file no set fits, and what it lacks."""

from arms_animation.core.closest_set import closest, roles_of

TABLE = {
    "left_hip": (("a", "davis", ("LASI", "RASI", "SACR"), False),
                 ("b", "marker", ("LHJC",), False)),
    "left_knee": (("a", "chord", ("LTHI", "@left_hip", "LKNE"), False),
                  ("b", "marker", ("LKJC",), False)),
    "back": (("a", "mean", ("LASI", "LPSI+RPSI"), False),),
}


def test_roles_are_the_markers_a_set_reads_once_each_without_joint_centres():
    assert roles_of(TABLE, "a") == ("LASI", "RASI", "SACR", "LTHI", "LKNE", "LPSI", "RPSI")
    assert roles_of(TABLE, "b") == ("LHJC", "LKJC")


def test_the_set_with_the_largest_share_present_is_named_with_what_it_lacks():
    present = {"LASI", "RASI", "LKNE", "LKJC"}
    found = closest(TABLE, ("a", "b"), present.__contains__)
    assert found.name == "b" and found.missing == ("LHJC",)
    found = closest(TABLE, ("a",), present.__contains__)
    assert found.lacks() == "SACR LTHI LPSI RPSI"  # four shown, no "more"
    assert closest(TABLE, ("c",), present.__contains__) is None
