; gisdsl 0.1.0: main problem of site `floor`
(define (problem floor_main)
  (:domain floor)
  (:objects
    robot1 - robot
    human1 - human
    bench_agentpose1 bench_agentpose2 - agentpose
    bench_itempose1 bench_itempose2 bench_toolpose1 robot1_thingpose1 human1_thingpose1 - thingpose
    screwdriver - tool
    plate - item
    step1 step2 - step
    nothing - no_thing
  )
  (:init
    ; constants: reachability of thing poses and hands
    (at bench_itempose1 bench_agentpose1)
    (at bench_itempose1 bench_agentpose2)
    (at bench_itempose2 bench_agentpose1)
    (at bench_itempose2 bench_agentpose2)
    (at bench_toolpose1 bench_agentpose1)
    (at bench_toolpose1 bench_agentpose2)
    (at robot1_thingpose1 robot1)
    (at human1_thingpose1 human1)
    ; constants: where things may be put down, and who may handle them
    (thing_placeable screwdriver bench_agentpose1)
    (thing_placeable screwdriver bench_agentpose2)
    (thing_placeable plate bench_agentpose1)
    (thing_placeable plate bench_agentpose2)
    (thing_for_agent screwdriver human1)
    (thing_for_agent plate robot1)
    (thing_for_agent plate human1)
    ; constants: moveable things
    (thing_moveable screwdriver)
    (thing_moveable plate)
    ; constants: process step configurations
    (process_step_connect plate step1 bench_itempose1)
    (process_step_fasten plate step2 screwdriver human1 bench_agentpose1)
    (process_step_fasten plate step2 screwdriver human1 bench_agentpose2)
    ; constants: activation rules
    (process_step_precedence_type1 plate step1 plate step2)
    ; constants: idle agents
    (not_acting robot1)
    (not_acting human1)
    (navigate_allowed robot1)
    (navigate_allowed human1)
    ; scene: agents
    (at robot1 bench_agentpose1)
    (at human1 bench_agentpose2)
    ; scene: things
    (at screwdriver bench_toolpose1)
    (at plate bench_itempose1)
    (at nothing bench_itempose2)
    (at nothing robot1_thingpose1)
    (at nothing human1_thingpose1)
    ; process-step status: todo (the enabled frontier)
    (process_step_todo plate step1)
    ; floor: the kind of each thing pose
    (item_pose bench_itempose1)
    (item_pose bench_itempose2)
    (tool_pose bench_toolpose1)
    ; floor: thing poses where no loose thing lies
    (no_loose_thing bench_itempose2)
    ; floor: steps whose activation has not fired
    (process_step_waiting plate step2)
  )
  (:goal (and
    (process_step_done plate step1)
    (process_step_done plate step2)
  ))
)
