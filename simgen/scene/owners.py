"""Who owns a pixel or a ray hit of a rendered scene: an actor (its track id, >= 0), the scenery, or nothing.

The labels (``simgen.labels``) build owner maps from the segmentation and the rays with these ids; the compositor
(``simgen.render.composite``) reads them to put a photo where nothing was drawn.
"""

BACKGROUND = -2  # owner id of pixels/rays with no geometry
SCENERY = -1  # owner id of geometry that belongs to no actor
