// Mirrors src/net.rs `eval`: neurons (hidden, then the two outputs) updated in place in index order,
// each product shifted to Q12 before summing. Returns (left, right, saturated).

fn eval_net(idx: u32, vals: ptr<function, array<i32, 334>>) -> vec3<i32> {
    let h = nets[idx];
    let hidden = h.hidden;
    var sat = 0;
    for (var n = 0u; n < hidden + 2u; n = n + 1u) {
        let range = neurons[h.neuron_offset + n];
        var sum = 0;
        for (var c = range.x; c < range.y; c = c + 1u) {
            let q = conns[c];
            sum = sum + (((q.x >> 9u) * val_at(vals, u32(q.x) & 511u)) >> 12u);
            sum = sum + (((q.y >> 9u) * val_at(vals, u32(q.y) & 511u)) >> 12u);
            sum = sum + (((q.z >> 9u) * val_at(vals, u32(q.z) & 511u)) >> 12u);
            sum = sum + (((q.w >> 9u) * val_at(vals, u32(q.w) & 511u)) >> 12u);
        }
        if (n < hidden) {
            (*vals)[NEURONS_AT + n] = squash(sum);
        } else {
            if (abs(sum) > 4096) {
                sat = 1;
            }
            (*vals)[NEURONS_AT + n] = clamp(sum, -4096, 4096);
        }
    }
    return vec3<i32>((*vals)[NEURONS_AT + hidden], (*vals)[NEURONS_AT + hidden + 1u], sat);
}
