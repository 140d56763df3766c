# streaming_gl's buffer and texture pages, read back from GL (headless, llvmpipe without a GPU).
ictinus_add_test(NAME streaming_gl SOURCES gl_pages_test.cpp LIBS ictinus::streaming_gl LABELS gl)
