#include "lamina/app.hpp"

int main(int argc, char **argv) { return lamina::runApplication(argc, argv); }
