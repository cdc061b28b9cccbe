; gisdsl 0.1.0: main problem of site `product_a`
(define (problem product_a_main)
  (:domain product_a)
  (:objects
    robot1 - robot
    human1 - human
    pallet1_agentpose1 workbench1_agentpose1 workbench1_agentpose2 - agentpose
    pallet1_itempose1 pallet1_itempose2 pallet1_itempose3 workbench1_itempose1 workbench1_itempose2 workbench1_itempose3 robot1_thingpose1 human1_thingpose1 - thingpose
    item1 item2 item3 - item
    step1 step2 - step
    nothing - no_thing
  )
  (:init
    ; constants: reachability of thing poses and hands
    (at pallet1_itempose1 pallet1_agentpose1)
    (at pallet1_itempose2 pallet1_agentpose1)
    (at pallet1_itempose3 pallet1_agentpose1)
    (at workbench1_itempose1 workbench1_agentpose1)
    (at workbench1_itempose1 workbench1_agentpose2)
    (at workbench1_itempose2 workbench1_agentpose1)
    (at workbench1_itempose2 workbench1_agentpose2)
    (at workbench1_itempose3 workbench1_agentpose1)
    (at workbench1_itempose3 workbench1_agentpose2)
    (at robot1_thingpose1 robot1)
    (at human1_thingpose1 human1)
    ; constants: where things may be put down, and who may handle them
    (thing_placeable item1 pallet1_agentpose1)
    (thing_placeable item1 workbench1_agentpose1)
    (thing_placeable item1 workbench1_agentpose2)
    (thing_placeable item2 pallet1_agentpose1)
    (thing_placeable item2 workbench1_agentpose1)
    (thing_placeable item2 workbench1_agentpose2)
    (thing_placeable item3 pallet1_agentpose1)
    (thing_placeable item3 workbench1_agentpose1)
    (thing_placeable item3 workbench1_agentpose2)
    (thing_for_agent item1 robot1)
    (thing_for_agent item1 human1)
    (thing_for_agent item2 robot1)
    (thing_for_agent item2 human1)
    (thing_for_agent item3 robot1)
    (thing_for_agent item3 human1)
    ; constants: moveable things
    (thing_moveable item1)
    (thing_moveable item2)
    (thing_moveable item3)
    ; constants: process step configurations
    (process_step_connect item1 step1 workbench1_itempose1)
    (process_step_manipulate item1 step2 nothing robot1 workbench1_agentpose1)
    (process_step_manipulate item1 step2 nothing robot1 workbench1_agentpose2)
    (process_step_manipulate item1 step2 nothing human1 workbench1_agentpose1)
    (process_step_manipulate item1 step2 nothing human1 workbench1_agentpose2)
    (process_step_connect item2 step1 workbench1_itempose2)
    (process_step_connect item3 step1 workbench1_itempose3)
    ; constants: activation rules
    (process_step_precedence_type1 item1 step1 item1 step2)
    ; constants: idle agents
    (not_acting robot1)
    (not_acting human1)
    (navigate_allowed robot1)
    (navigate_allowed human1)
    ; scene: agents
    (at robot1 pallet1_agentpose1)
    (at human1 workbench1_agentpose1)
    (free workbench1_agentpose2)
    ; scene: things
    (at item1 pallet1_itempose1)
    (at item2 pallet1_itempose2)
    (at item3 pallet1_itempose3)
    (at nothing workbench1_itempose1)
    (at nothing workbench1_itempose2)
    (at nothing workbench1_itempose3)
    (at nothing robot1_thingpose1)
    (at nothing human1_thingpose1)
    ; process-step status: todo (the enabled frontier)
    (process_step_todo item1 step1)
    (process_step_todo item2 step1)
    (process_step_todo item3 step1)
    ; floor: the kind of each thing pose
    (item_pose pallet1_itempose1)
    (item_pose pallet1_itempose2)
    (item_pose pallet1_itempose3)
    (item_pose workbench1_itempose1)
    (item_pose workbench1_itempose2)
    (item_pose workbench1_itempose3)
    ; floor: thing poses where no loose thing lies
    (no_loose_thing workbench1_itempose1)
    (no_loose_thing workbench1_itempose2)
    (no_loose_thing workbench1_itempose3)
    ; floor: steps whose activation has not fired
    (process_step_waiting item1 step2)
  )
  (:goal (and
    (process_step_done item1 step1)
    (process_step_done item1 step2)
    (process_step_done item2 step1)
    (process_step_done item3 step1)
  ))
)
