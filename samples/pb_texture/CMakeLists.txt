ictinus_add_sample(NAME pb_texture_sample SOURCES main.cpp LIBS ictinus::pb_texture ictinus::pb_texture_gl ictinus::streaming ictinus::shlight)
# The default input (no argument): the Stanford bunny of scripts/setup.sh, or $ICTINUS_DATA_DIR at run time.
target_compile_definitions(pb_texture_sample PRIVATE PB_TEXTURE_DEFAULT_DATA_DIR="${PROJECT_SOURCE_DIR}/.cache/data")
