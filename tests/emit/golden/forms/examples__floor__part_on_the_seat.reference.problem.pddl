; gisdsl 0.1.0: main problem of site `part_on_the_seat`
(define (problem part_on_the_seat_main)
  (:domain part_on_the_seat)
  (:objects
    r1 - robot
    wb_agentpose1 pal_agentpose1 - agentpose
    wb_itempose1 pal_itempose1 pal_itempose2 r1_thingpose1 - thingpose
    base part - item
    step1 - step
    nothing - no_thing
  )
  (:init
    ; constants: reachability of thing poses and hands
    (at wb_itempose1 wb_agentpose1)
    (at pal_itempose1 pal_agentpose1)
    (at pal_itempose2 pal_agentpose1)
    (at r1_thingpose1 r1)
    ; constants: where things may be put down, and who may handle them
    (thing_placeable base pal_agentpose1)
    (thing_placeable base wb_agentpose1)
    (thing_placeable part pal_agentpose1)
    (thing_placeable part wb_agentpose1)
    (thing_for_agent base r1)
    (thing_for_agent part r1)
    ; constants: moveable things
    (thing_moveable base)
    (thing_moveable part)
    ; constants: process step configurations
    (process_step_connect base step1 wb_itempose1)
    (process_step_connect part step1 wb_itempose1)
    ; constants: activation rules
    (process_step_precedence_type1 base step1 part step1)
    ; constants: idle agents
    (not_acting r1)
    (navigate_allowed r1)
    ; scene: agents
    (at r1 wb_agentpose1)
    (free pal_agentpose1)
    ; scene: things
    (at base pal_itempose1)
    (at part wb_itempose1)
    (at nothing pal_itempose2)
    (at nothing r1_thingpose1)
    ; process-step status: todo (the enabled frontier)
    (process_step_todo base step1)
  )
  (:goal (and
    (process_step_done base step1)
    (process_step_done part step1)
  ))
)
