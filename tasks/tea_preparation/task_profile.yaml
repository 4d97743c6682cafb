# Tea preparation (paper §5.3): the perception monitor is always on; the intent monitor
# tracks the person's recipe; the behaviour tree dispatches the six interventions from the
# skill catalog, the model handles utterances it does not cover.
name: tea_preparation
description: Kettle-based tea preparation with a fetching and tidying robot.
sop: >-
  Make a cup of tea. Walk to the kettle and open its lid; the robot brings the water
  bottle. Fill the kettle; the robot closes the lid, switches the kettle on and puts the
  water back, then stages the cup and the tea bags. Pour the water, let the tea steep,
  take the bag out; the robot returns the tea bags to the shelf.
workflow_config:
  monitors:
    - name: perception
      plugin: perception
      priority: 60
      slow: true
      every_s: 1.0
      config:
        # The paper's setting: a SAM 3 segmentation service prompted with the scene's
        # classes (docs/perception.md, "Segmentation service wire format").
        backend: http
        http:
          url: http://127.0.0.1:8090/segment
          prompts: [shelf, counter, bottle, kettle, cup, box]
          min_score: 0.4
        regions:
          shelf: [storage_shelf]
          counter: [counter]
        objects:
          bottle: [water_bottle]
          kettle: [kettle]
          cup: [cup]
          box: [tea_bag]
        storage_region: storage_shelf
    - name: intent
      plugin: intent
      priority: 50
      step_states: true
      slow: true
      every_s: 2.0
      config:
        endpoint: default
        previous_state: self
    - name: replay
      plugin: replay
      enabled: false
      step_states: true
      config:
        annotations: source
    # Model-free intent from the frames (docs/intent.md): the default run's intent source
    # when no model answers. Zone centres are the twin camera's pixels of the counter's
    # slots; the robot's steps complete through its skills' effects.
    - name: observed_progress
      plugin: observed_progress
      enabled: false
      priority: 50
      step_states: true
      config:
        hands:
          ranges: [{lo: [3, 60, 170], hi: [18, 150, 255]}]
          min_area_px: 80
          body_edge: bottom
        zones:
          kettle: {center_px: [246, 286]}
          water_bottle: {center_px: [186, 250]}
          cup: {center_px: [330, 225]}
          tea_bag: {center_px: [357, 202]}
        steps:
          start: {cues: []}
          approach_kettle: {cues: [kettle], expected_s: 5}
          fill_kettle: {cues: [water_bottle, kettle], expected_s: 9, sets: {kettle_filled: true}}
          pour_water: {cues: [kettle, cup], expected_s: 8}
          brew_tea: {cues: [tea_bag, cup], expected_s: 20, sets: {tea_steeped: true}}
          remove_tea_bag: {cues: [cup, tea_bag], expected_s: 4}
          task_complete: {cues: []}
    # Object attributes a camera cannot see (the kettle's lid, whether it holds water) as
    # a simulator reports them: the workspace twin's object_attributes events
    # (docs/twin.md). With no simulator nothing arrives and the monitor stays silent.
    - name: sim_poses
      plugin: sim_poses
      priority: 70
      config:
        attributes:
          kettle: [lid, filled, power]
  decision_engine:
    plugin: hybrid_bt
    mode: hybrid
    config:
      model_endpoint: default
  skill_executors:
    - name: prog
      plugin: prog
      config:
        programs: programs
        named_positions: named_positions.json
  loop:
    rate_hz: 10
safety_rules:
  - id: robot_fault
    condition: robot.status == error
    decision: ABORT
    message: The robot reported an error; the task is stopped.
reactive_rules:
  - id: stop_word
    on: utterance
    match: stop
    decision: EXECUTE_ACTION
    skill: stop_robot
  - id: thanks
    on: utterance
    match: thank you
    decision: SPEAK
    message: You are welcome. Enjoy your tea.
model_endpoints:
  default:
    base_url: http://127.0.0.1:8080/v1
    model: qwen2.5-vl-7b-instruct
    api_key_env: AURA_API_KEY
    timeout_s: 30
    max_retries: 3
    temperature: 0.0
action_mapping:
  bring_water: bring_water_bottle
  boil_water: close_lid_and_switch_on_kettle
  return_water: return_water_bottle
  bring_cup: stage_cup
  bring_tea: stage_tea_bag
  return_tea: return_tea_bag
  stop: stop_robot
intent:
  confidence_threshold: 0.5
