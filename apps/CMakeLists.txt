# One binary per app, all in build/bin/. Apps are thin: parse, load config, call the library.
add_compile_definitions(SMARTWAY_VERSION="${PROJECT_VERSION}")
smartway_app(smartway_info DEPS smartway_core)
smartway_app(gen_scenes DEPS smartway_sim)
smartway_app(render_pano DEPS smartway_sim)
smartway_app(build_waypoint_data DEPS smartway_data)
smartway_app(train_waypoint DEPS smartway_train TORCH)
smartway_app(eval_waypoint DEPS smartway_train TORCH)
smartway_app(export_torchscript DEPS smartway_model TORCH)
