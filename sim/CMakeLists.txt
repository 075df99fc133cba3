set(UAVSIM_SIM_SOURCES expect.cpp heightmap.cpp metrics.cpp recorder.cpp scene.cpp sim.cpp world.cpp)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sweep.cpp)
  list(APPEND UAVSIM_SIM_SOURCES sweep.cpp)
endif()
add_library(uavsim_sim ${UAVSIM_SIM_SOURCES})
target_link_libraries(uavsim_sim PUBLIC uavsim_planner PkgConfig::BULLET nlohmann_json::nlohmann_json
                                 PRIVATE lodepng::lodepng)
