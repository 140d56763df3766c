ictinus_add_sample(NAME viewer SOURCES main.cpp)
