add_library(uavsim_sim heightmap.cpp metrics.cpp recorder.cpp scene.cpp sim.cpp world.cpp)
target_link_libraries(uavsim_sim PUBLIC uavsim_planner PkgConfig::BULLET nlohmann_json::nlohmann_json
                                 PRIVATE lodepng::lodepng)
