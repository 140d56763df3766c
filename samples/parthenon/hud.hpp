// samples/parthenon/hud.hpp: what the demo shows of itself: the windowed HUD
// (the time of day, a switch per module, the view, what streaming and occlusion
// did this frame) and the same figures as --stats fields.
#pragma once

#include "options.hpp"

#include <ictinus/core/lod.hpp>
#include <ictinus/occlusion/two_pass.hpp>
#include <ictinus/pipeline/gl_streamer.hpp>

#include <imgui.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <optional>
#include <string>

namespace ictinus::parthenon {

// What the HUD shows and changes: the demo's own state, by reference (the values
// held by value are fixed once the demo has started).
struct Hud {
  float& hour;
  std::optional<float>& fixed_hour;
  DemoOptions& o;
  bool has_statues;
  std::string& view;
  bool coarse_views;                     // the "hidden" and "nodes" views' renderer exists
  const pipeline::GlStreamer* streamer;  // null in the baseline
  const pipeline::StreamerFrameStats& streamed;
  const occlusion::TwoPassCounts& culled;
  const LodBands& bands;
  bool textured;
};

inline void draw_hud(const Hud& h) {
  ImGui::SliderFloat("time of day", &h.hour, 6.0f, 19.0f, clock_text(h.hour).c_str());
  if (!h.fixed_hour) ImGui::SliderFloat("sky minutes / s", &h.o.day_speed, 0.0f, 60.0f);
  h.fixed_hour = h.hour;  // the slider owns the clock once the window is up
  ImGui::SliderFloat("exposure", &h.o.exposure, 0.5f, 30.0f, "%.1f", ImGuiSliderFlags_Logarithmic);
  if (h.has_statues) {
    bool fading = h.o.statue_fade < 0.0f;
    ImGui::Checkbox("statues fade", &fading);
    if (!fading) {
      h.o.statue_fade = std::max(h.o.statue_fade, 0.0f);
      ImGui::SameLine();
      ImGui::SliderFloat("museum .. pediment", &h.o.statue_fade, 0.0f, 1.0f);
    } else {
      h.o.statue_fade = -1.0f;
    }
  }
  bool shadows_on = !h.o.no_shadows, occlusion_on = !h.o.no_occlusion, haze_on = !h.o.no_haze,
       clouds_on = !h.o.no_clouds, ao_on = !h.o.no_ao, auto_lod = !h.o.no_auto_lod;
  ImGui::Checkbox("shadows", &shadows_on);
  ImGui::SameLine();
  ImGui::Checkbox("occlusion", &occlusion_on);
  ImGui::SameLine();
  ImGui::Checkbox("AO", &ao_on);
  ImGui::Checkbox("haze", &haze_on);
  ImGui::SameLine();
  ImGui::Checkbox("clouds", &clouds_on);
  ImGui::SameLine();
  ImGui::Checkbox("auto LOD", &auto_lod);
  h.o.no_shadows = !shadows_on, h.o.no_occlusion = !occlusion_on, h.o.no_haze = !haze_on, h.o.no_clouds = !clouds_on;
  h.o.no_ao = !ao_on, h.o.no_auto_lod = !auto_lod;
  // The view: lit, or a debug view (the LOD colours among them).
  static const char* const kViews[] = {"", "lod", "albedo", "ao", "shadow", "hidden", "nodes"};
  static const char* const kViewNames[] = {"lit", "LOD colours", "albedo", "AO", "shadow", "hidden", "CBH nodes"};
  const int view_count = h.coarse_views ? 7 : 5;
  int chosen = 0;
  for (int i = 0; i < view_count; ++i)
    if (h.view == kViews[i]) chosen = i;
  if (ImGui::Combo("view", &chosen, kViewNames, view_count)) h.view = kViews[chosen];
  if (h.streamer) {
    const streaming::ResidencyStats& r = h.streamed.residency;
    ImGui::Text("system %.0f / %.0f MB, video %.0f / %.0f MB", double(r.system_bytes) / 1e6, h.o.system_mb,
                double(r.video_bytes) / 1e6, h.o.video_mb);
    ImGui::Text("clusters: %u streamed, %u from the CBH; %u unavailable", h.streamed.clusters_streamed,
                h.streamed.clusters_via_cbh, r.unavailable);
    ImGui::Text("occlusion: %u of %u hidden, %u drawn first, %u second", h.culled.hidden, h.culled.candidates,
                h.culled.first, h.culled.second);
    ImGui::Text("k %.2f  s %.2f  %s", double(h.bands.k), double(h.bands.s),
                h.textured ? "textured (texture LOD)" : "procedural marble");
  }
}

// The --stats fields of the streamed scene this frame: memory, streaming,
// occlusion, the LOD bands (and their screen bound, `max_k`, where one is set).
inline void streaming_fields(nlohmann::json& fields, const Hud& h, const pipeline::StreamerOptions& options,
                             std::optional<float> max_k) {
  const streaming::ResidencyStats& r = h.streamed.residency;
  fields["system_bytes"] = r.system_bytes;
  fields["video_bytes"] = r.video_bytes;
  fields["video_page_bytes"] = h.streamer->page_bytes();
  fields["system_budget"] = options.residency.system_budget;
  fields["video_budget"] = options.residency.video_budget;
  fields["unavailable"] = r.unavailable;
  fields["uploads"] = r.uploads;
  fields["load_errors"] = h.streamed.load_errors;
  fields["clusters_via_cbh"] = h.streamed.clusters_via_cbh;
  fields["clusters_streamed"] = h.streamed.clusters_streamed;
  // Two-pass occlusion culling of the fine clusters (with --no-occlusion all drawn first).
  fields["occlusion_candidates"] = h.culled.candidates;
  fields["occlusion_first_pass"] = h.culled.first;
  fields["occlusion_second_pass"] = h.culled.second;
  fields["occlusion_hidden"] = h.culled.hidden;
  fields["lod_k"] = h.bands.k;
  if (max_k) fields["lod_max_k"] = *max_k;
  fields["lod_s"] = h.bands.s;
}

}  // namespace ictinus::parthenon
