# The room of sim/worlds/room.yaml as the planner mapped it exploring (test/scenarios/nav_explore.yaml,
# saved with planner.map.save_file): nav2 map_server format, the image beside this file.
image: room.pgm
mode: trinary
resolution: 0.05
origin: [-8, -8, 0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
