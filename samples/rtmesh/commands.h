#pragma once
#include <string>
#include <vector>

#include "rt_mesh/core/mesh.h"

int cmd_regularize(const std::vector<std::string>& args);
int cmd_bake(const std::vector<std::string>& args);
int cmd_verify(const std::vector<std::string>& args);
int cmd_info(const std::vector<std::string>& args);
int cmd_lod(const std::vector<std::string>& args);
int cmd_bench(const std::vector<std::string>& args);
int cmd_render(const std::vector<std::string>& args);
int cmd_morph_bake(const std::vector<std::string>& args);
int cmd_morph(const std::vector<std::string>& args);

// cmd_lod.cpp: "x,y,z" values of --roi -> points (UsageError naming the command).
std::vector<rtm::Vec3> parse_roi_points(const std::vector<std::string>& values, const std::string& command);
