; gisdsl 0.1.0: main problem of site `item_on_a_tool_pose`
(define (problem item_on_a_tool_pose_main)
  (:domain item_on_a_tool_pose)
  (:objects
    r1 - robot
    wb_agentpose1 pal_agentpose1 tb_agentpose1 - agentpose
    wb_itempose1 wb_toolpose1 pal_itempose1 tb_toolpose1 r1_thingpose1 - thingpose
    t1 - tool
    b a - item
    step1 - step
    nothing - no_thing
  )
  (:init
    ; constants: reachability of thing poses and hands
    (at wb_itempose1 wb_agentpose1)
    (at wb_toolpose1 wb_agentpose1)
    (at pal_itempose1 pal_agentpose1)
    (at tb_toolpose1 tb_agentpose1)
    (at r1_thingpose1 r1)
    ; constants: where things may be put down, and who may handle them
    (thing_placeable t1 tb_agentpose1)
    (thing_placeable t1 wb_agentpose1)
    (thing_placeable b wb_agentpose1)
    (thing_placeable a pal_agentpose1)
    (thing_placeable a wb_agentpose1)
    (thing_for_agent t1 r1)
    (thing_for_agent b r1)
    (thing_for_agent a r1)
    ; constants: moveable things
    (thing_moveable t1)
    (thing_moveable b)
    (thing_moveable a)
    ; constants: process step configurations
    (process_step_fetch_item a step1 r1 wb_agentpose1)
    (process_step_manipulate b step1 t1 r1 wb_agentpose1)
    ; constants: activation rules
    (process_step_precedence_type1 a step1 b step1)
    ; constants: idle agents
    (not_acting r1)
    (navigate_allowed r1)
    ; scene: agents
    (at r1 wb_agentpose1)
    (free pal_agentpose1)
    (free tb_agentpose1)
    ; scene: things
    (at t1 tb_toolpose1)
    (at b wb_itempose1)
    (at nothing wb_toolpose1)
    (at nothing pal_itempose1)
    (at nothing r1_thingpose1)
    ; process-step status: todo (the enabled frontier)
    (process_step_todo a step1)
    ; floor: the kind of each thing pose
    (item_pose wb_itempose1)
    (tool_pose wb_toolpose1)
    (item_pose pal_itempose1)
    (tool_pose tb_toolpose1)
    ; floor: thing poses where no loose thing lies
    (no_loose_thing wb_toolpose1)
    (no_loose_thing pal_itempose1)
    ; floor: steps whose activation has not fired
    (process_step_waiting b step1)
  )
  (:goal (and
    (process_step_done a step1)
    (process_step_done b step1)
  ))
)
