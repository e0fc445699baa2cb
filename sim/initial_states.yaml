# Initial states of the robot (sim/README.md). Standing states start on the floor with the wheels
# touching; resting states (paper IV-C, Fig. 5) are placed near their posture and settle for
# settle_s with the hips holding their angle and the wheels free, before t = 0.
initial_states:
  standing:        {kind: standing, height_m: 0.45}
  standing_low:    {kind: standing, height_m: 0.33}
  standing_high:   {kind: standing, height_m: 0.62}
  # The paper's step jump (V-B, sim/worlds/step_10cm.yaml): the axle 0.9 m before the step's edge.
  before_step_10cm: {kind: standing, height_m: 0.45, position_xy_m: [0.579, 0.0]}
  # In the east half of sim/worlds/room.yaml, facing west (test/scenarios/nav_on_saved_map.yaml).
  room_east: {kind: standing, height_m: 0.45, position_xy_m: [6.2, -0.3], yaw_rad: 3.14159265}
  # Where they settle with config/sim.yaml's bumpers: sim/README.md, "Resting positions".
  # Laying: on its back on the rear plate, legs retracted, wheels off the floor.
  laying:          {kind: resting, pitch_rad: -1.6, height_m: 0.33, drop_height_m: 0.01, settle_s: 2.0}
  # Sitting: leaning back on the wheels and the rear bar, legs extended.
  sitting:         {kind: resting, pitch_rad: -1.2, height_m: 0.62, drop_height_m: 0.01, settle_s: 2.0}
  # Planking: tipped forward onto the wheels, the knees and the front bar.
  planking:        {kind: resting, pitch_rad: 1.2, height_m: 0.45, drop_height_m: 0.01, settle_s: 2.0}
  # Sideways: on one leg and one wheel.
  sideways:        {kind: resting, roll_rad: 1.45, height_m: 0.45, drop_height_m: 0.01, settle_s: 2.0}
  # Held in the air (tests of free fall).
  airborne:        {kind: free, height_m: 0.45, drop_height_m: 1.0}
