"""Every public name of the curves package imports, from the package and from squidgets3d."""

from __future__ import annotations


def test_public_names() -> None:
    import squidgets3d
    from squidgets3d import curves

    for name in (
        "SquidgetCurve",
        "abstraction_curves",
        "rig_curves",
        "FEATURE_KINDS",
        "FeatureKind",
        "CURVE_KINDS",
        "CurveKind",
    ):
        assert hasattr(curves, name), name
    assert squidgets3d.SquidgetCurve is curves.SquidgetCurve
    assert squidgets3d.abstraction_curves is curves.abstraction_curves
    assert squidgets3d.rig_curves is curves.rig_curves
    assert curves.FEATURE_KINDS == ("silhouette", "crease", "boundary")
