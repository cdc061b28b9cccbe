; gisdsl 0.1.0: main problem of site `small_site`
(define (problem small_site_main)
  (:domain small_site)
  (:objects
    robot1 - robot
    human1 - human
    pallet1_agentpose1 toolsbench_agentpose1 workbench1_agentpose1 workbench1_agentpose2 - agentpose
    pallet1_itempose1 pallet1_itempose2 pallet1_itempose3 toolsbench_toolpose1 toolsbench_toolpose2 workbench1_itempose1 workbench1_itempose2 workbench1_toolpose1 robot1_thingpose1 human1_thingpose1 - thingpose
    screwdriver - tool
    plate bolt1 bolt2 - item
    step1 step2 - step
    nothing - no_thing
  )
  (:init
    ; constants: reachability of thing poses and hands
    (at pallet1_itempose1 pallet1_agentpose1)
    (at pallet1_itempose2 pallet1_agentpose1)
    (at pallet1_itempose3 pallet1_agentpose1)
    (at toolsbench_toolpose1 toolsbench_agentpose1)
    (at toolsbench_toolpose2 toolsbench_agentpose1)
    (at workbench1_itempose1 workbench1_agentpose1)
    (at workbench1_itempose1 workbench1_agentpose2)
    (at workbench1_itempose2 workbench1_agentpose1)
    (at workbench1_itempose2 workbench1_agentpose2)
    (at workbench1_toolpose1 workbench1_agentpose1)
    (at workbench1_toolpose1 workbench1_agentpose2)
    (at robot1_thingpose1 robot1)
    (at human1_thingpose1 human1)
    ; constants: where things may be put down, and who may handle them
    (thing_placeable screwdriver toolsbench_agentpose1)
    (thing_placeable screwdriver workbench1_agentpose1)
    (thing_placeable screwdriver workbench1_agentpose2)
    (thing_placeable plate pallet1_agentpose1)
    (thing_placeable plate workbench1_agentpose1)
    (thing_placeable plate workbench1_agentpose2)
    (thing_placeable bolt1 pallet1_agentpose1)
    (thing_placeable bolt1 workbench1_agentpose1)
    (thing_placeable bolt1 workbench1_agentpose2)
    (thing_placeable bolt2 pallet1_agentpose1)
    (thing_placeable bolt2 workbench1_agentpose1)
    (thing_placeable bolt2 workbench1_agentpose2)
    (thing_for_agent screwdriver human1)
    (thing_for_agent plate robot1)
    (thing_for_agent plate human1)
    (thing_for_agent bolt1 robot1)
    (thing_for_agent bolt1 human1)
    (thing_for_agent bolt2 robot1)
    (thing_for_agent bolt2 human1)
    ; constants: moveable things
    (thing_moveable screwdriver)
    (thing_moveable bolt1)
    (thing_moveable bolt2)
    ; constants: process step configurations
    (process_step_connect plate step1 workbench1_itempose1)
    (process_step_connect bolt1 step1 workbench1_itempose1)
    (process_step_connect bolt2 step1 workbench1_itempose1)
    (process_step_tighten bolt1 step2 screwdriver human1 workbench1_agentpose1)
    (process_step_tighten bolt1 step2 screwdriver human1 workbench1_agentpose2)
    (process_step_tighten bolt2 step2 screwdriver human1 workbench1_agentpose1)
    (process_step_tighten bolt2 step2 screwdriver human1 workbench1_agentpose2)
    ; constants: activation rules
    (process_step_precedence_type1 plate step1 bolt1 step1)
    (process_step_precedence_type1 plate step1 bolt2 step1)
    (process_step_precedence_type1 bolt1 step1 bolt1 step2)
    (process_step_precedence_type1 bolt2 step1 bolt2 step2)
    ; constants: idle agents
    (not_acting robot1)
    (not_acting human1)
    (navigate_allowed robot1)
    (navigate_allowed human1)
    ; scene: agents
    (at robot1 pallet1_agentpose1)
    (at human1 workbench1_agentpose1)
    (free toolsbench_agentpose1)
    (free workbench1_agentpose2)
    ; scene: things
    (at screwdriver toolsbench_toolpose1)
    (at plate pallet1_itempose1)
    (at bolt1 pallet1_itempose2)
    (at bolt2 pallet1_itempose3)
    (at nothing toolsbench_toolpose2)
    (at nothing workbench1_itempose1)
    (at nothing workbench1_itempose2)
    (at nothing workbench1_toolpose1)
    (at nothing robot1_thingpose1)
    (at nothing human1_thingpose1)
    ; process-step status: todo (the enabled frontier)
    (process_step_todo plate step1)
    ; floor: the kind of each thing pose
    (item_pose pallet1_itempose1)
    (item_pose pallet1_itempose2)
    (item_pose pallet1_itempose3)
    (tool_pose toolsbench_toolpose1)
    (tool_pose toolsbench_toolpose2)
    (item_pose workbench1_itempose1)
    (item_pose workbench1_itempose2)
    (tool_pose workbench1_toolpose1)
    ; floor: thing poses where no loose thing lies
    (no_loose_thing pallet1_itempose1)
    (no_loose_thing toolsbench_toolpose2)
    (no_loose_thing workbench1_itempose1)
    (no_loose_thing workbench1_itempose2)
    (no_loose_thing workbench1_toolpose1)
    ; floor: steps whose activation has not fired
    (process_step_waiting bolt1 step1)
    (process_step_waiting bolt2 step1)
    (process_step_waiting bolt1 step2)
    (process_step_waiting bolt2 step2)
  )
  (:goal (and
    (process_step_done plate step1)
    (process_step_done bolt1 step1)
    (process_step_done bolt2 step1)
    (process_step_done bolt1 step2)
    (process_step_done bolt2 step2)
  ))
)
