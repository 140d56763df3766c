// ictinus/gl/gl.hpp: OpenGL 4.5 core through libepoxy. Include this, never <GL/gl.h>.
#pragma once

#include <epoxy/gl.h>
