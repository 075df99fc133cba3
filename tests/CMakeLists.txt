# suites mirror the source folders: models/x.cpp <-> tests/models/x_test.cpp
uavsim_add_test(models_test SOURCES models/kinematics_test.cpp models/pointmass_test.cpp
                LIBS uavsim_models)
uavsim_add_test(planner_test SOURCES planner/formation_test.cpp planner/priority_test.cpp
                planner/apf_planner_test.cpp planner/geometry_test.cpp LIBS uavsim_planner)
uavsim_add_test(sim_test SOURCES sim/scene_test.cpp sim/world_test.cpp sim/sim_test.cpp
                sim/scenes_test.cpp LIBS uavsim_sim)
if(TARGET uavsim_render)
  add_subdirectory(sim/render)
endif()
