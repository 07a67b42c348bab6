"""What every model builds on: :mod:`.errors` (ModelInputError, require_positive), :mod:`.limits` (the bounds
on the work one call may ask for) and :mod:`.spatial` (rotations, homogeneous transforms, the orientation
representations and their conversions, the rotation vector; ch. 2)."""
