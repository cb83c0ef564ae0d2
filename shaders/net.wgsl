// Mirrors src/net.rs `role_value`: the role input of the robot of rank `rank` in teams of `team_size`,
// Q12, from -1 (rank 0) to +1 (the last); integer division truncates toward zero as in Rust.
fn role_value(rank: u32, team_size: u32) -> i32 {
    if (team_size < 2u) {
        return 0;
    }
    let last = i32(team_size) - 1;
    return (2 * i32(rank) - last) * VAL_ONE / last;
}

// Mirrors src/net.rs `eval`: neurons (hidden, then the two outputs) updated in place in index order,
// each product shifted to Q12 before summing. Returns (left, right, saturated).

fn eval_net(idx: u32) -> vec3<i32> {
    // the genome's element in worlds_and_nets (layout.wgsl): its first neuron's element, hidden neurons
    let h = bitcast<vec4<u32>>(worlds_and_nets[dispatch.nets_at + idx]);
    let hidden = h.y;
    var sat = 0;
    for (var n = 0u; n < hidden + N_OUTPUTS; n = n + 1u) {
        // the neuron's connections: elements range.x to range.y
        let range = bitcast<vec4<u32>>(worlds_and_nets[h.x + n]);
        var sum = 0;
        for (var c = range.x; c < range.y; c = c + 1u) {
            let q = worlds_and_nets[c];
            sum = sum + (((q.x >> SOURCE_BITS) * val_at(u32(q.x) & SOURCE_MASK)) >> VAL_SHIFT);
            sum = sum + (((q.y >> SOURCE_BITS) * val_at(u32(q.y) & SOURCE_MASK)) >> VAL_SHIFT);
            sum = sum + (((q.z >> SOURCE_BITS) * val_at(u32(q.z) & SOURCE_MASK)) >> VAL_SHIFT);
            sum = sum + (((q.w >> SOURCE_BITS) * val_at(u32(q.w) & SOURCE_MASK)) >> VAL_SHIFT);
        }
        if (n < hidden) {
            vals[NEURONS_AT + n] = squash(sum);
        } else {
            if (abs(sum) > VAL_ONE) {
                sat = 1;
            }
            vals[NEURONS_AT + n] = clamp(sum, -VAL_ONE, VAL_ONE);
        }
    }
    return vec3<i32>(vals[NEURONS_AT + hidden], vals[NEURONS_AT + hidden + 1u], sat);
}
