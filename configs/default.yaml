# p2p default configuration: runs fully offline on a laptop CPU, with no model weights.
# Validated by p2p_core.config.P2PConfig; editors can check it with configs/schema.json.
# Precedence (lowest first): these values < P2P__SECTION__KEY environment variables
# < --set section.key=value on the command line.
# yaml-language-server: $schema=./schema.json

run:
  seed: 0
  heads: 8
  out_dir: runs
  world: {x: 20, y: 20, z: 20}
  max_prompt_chars: 2000
  task_runner: {kind: threads, max_workers: 4, dask_address: null}  # or processes, dask
  head_processes: true  # procedural/mesh heads in one process per core (false: in the threads)
  head_check_budget_s: 12.0  # then a head that starts after one has an order skips its check (null: all check)
  max_candidates_tried: 8   # best-ranked candidates taken through the robot chain (all heads)
  reallocations: 4          # re-allocations without a choice motion planning failed on

plugins:
  allow: null      # null: every installed plugin may load
  deny: []

# One plugin per stage, by entry-point name (`p2p plugins` lists what is installed), each with
# its own params. A stage set to null is skipped and the chain of later stages ends there.
generator: {name: procedural, params: {}}
ranker: {name: physical, params: {}}
stability: {name: piqp, params: {}}
# The sequencer asks only what the GP4 cell's arms can do: a press on one stud where a brick
# is held by one (its lever tool), pushes from below and place-ups no lower than layer 7 (the
# tool and its sensor come in under the brick), and holds from the top at least 16 studs from
# a press from the top (the two force sensors are 116 mm across; docs/sequence.md).
sequencer: {name: disassembly, params: {time_budget_s: 20.0, small_press: true,
                                        support_from_below_min_layer: 7,
                                        place_up_min_layer: 7,
                                        top_hold_min_distance_studs: 16.0}}
# When the sequencer finds no order, the repairer edits the design (re-tiles around the
# bricks it cannot place, props their presses) and the sequencer judges again (docs/repair.md).
repairer: {name: retile, params: {}}
# The one workcell of the run, used by the allocator, the motion planner and the robot: a cell
# shipped with p2p by name, or a cell YAML by path; null: gp4_dual (docs/workcell.md).
workcell: {cell: null}
allocator: {name: milp, params: {}}   # supply: the cell's auto (single bricks or stations, docs/workcell.md)
motion_planner: {name: rrtconnect, params: {}}
scheduler: {name: tpg, params: {}}
robot: {name: pybullet, params: {}}       # the digital twin (also the collision world)
renderer: {name: raster, params: {}}   # pictures of candidates and the stability heat map
