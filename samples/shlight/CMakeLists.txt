ictinus_add_sample(NAME shlight_sample SOURCES main.cpp LIBS ictinus::shlight ictinus::shlight_gl)
# Where the default mesh and skies are (scripts/setup.sh); ICTINUS_DATA_DIR overrides it at run time.
target_compile_definitions(shlight_sample PRIVATE SHLIGHT_DEFAULT_DATA_DIR="${PROJECT_SOURCE_DIR}/.cache/data")
