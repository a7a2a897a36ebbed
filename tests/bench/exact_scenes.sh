# The scenes of exact integration's benchmarks (bench_exact.sh,
# bench_exact_ratio.sh): write_exact_scenes DIR WIDTH HEIGHT writes
# DIR/fence.json (period 16 px, 48 px/frame = 3 slats per frame),
# DIR/star.json (36 spokes, 12 px/frame) and DIR/wheel.json (8 spokes,
# 0.1125 turns/frame), star and wheel of radius HEIGHT/2 - 8 at the centre.
write_exact_scenes() {
  local dir="$1" W="$2" H="$3"
  local cx=$((W / 2)) cy=$((H / 2)) r=$((H / 2 - 8))
  cat > "$dir/fence.json" <<J
{ "width": $W, "height": $H, "objects": [ { "type": "fence", "period": 16, "duty": 0.5,
  "motion": { "velocity": [48, 0] } } ] }
J
  cat > "$dir/star.json" <<J
{ "width": $W, "height": $H, "objects": [ { "type": "star", "center": [$cx, $cy], "radius": $r,
  "spokes": 36, "motion": { "velocity": [12, 0] } } ] }
J
  cat > "$dir/wheel.json" <<J
{ "width": $W, "height": $H, "background": [0.05, 0.05, 0.05], "objects": [ { "type": "wheel",
  "center": [$cx, $cy], "radius": $r, "spokes": 8, "spoke_width": 6, "rim_width": 6, "hub_radius": 8,
  "motion": { "angular_velocity": 0.1125 } } ] }
J
}
