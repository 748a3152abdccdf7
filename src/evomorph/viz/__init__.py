"""Pictures of robots and terrains: frames, stills, videos and the viewer from MuJoCo's renderer
(on the evaluator's own episode), matplotlib drawings of bodies, the hill-shade, and the figures
that show robots or terrains. Above sim/ and analysis/; nothing below imports it."""
