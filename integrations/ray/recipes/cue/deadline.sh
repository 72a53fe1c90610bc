# Deadline Command Line job (plugin CommandLine, "Chunk Size" frames per task): Deadline
# replaces <STARTFRAME> and <ENDFRAME> in the arguments with the task's frame range.
exploder render /shared/shots/sh010/explosion.toml -o /shared/shots/sh010/frames --frames 1000 --size 1920x1080 --start-frame <STARTFRAME> --end-frame <ENDFRAME> --resume
