# OpenCue layer command (a chunked layer: `chunk` frames per task). Cuebot replaces
# #FRAME_START# and #FRAME_END# with the task's first and last frame. SCENE and OUT are on
# the shared storage; --resume lets a retried frame task finish what a killed one left.
exploder render /shared/shots/sh010/explosion.toml -o /shared/shots/sh010/frames --frames 1000 --size 1920x1080 --start-frame #FRAME_START# --end-frame #FRAME_END# --resume
