add_library(uavsim_planner apf_planner.cpp assignment.cpp controller.cpp formation.cpp geometry.cpp guidance.cpp mission.cpp priority.cpp)
target_link_libraries(uavsim_planner PUBLIC uavsim_models)
