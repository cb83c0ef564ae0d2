#!/usr/bin/env python3
"""neat-python's RecurrentNetwork on ctf-evo's peer networks: activations per second, one thread.

Each network file (../nets/net-N.json: 151 inputs keyed -1..-151, outputs 0 and 1, hidden 2.., each
node's bias, the connections) becomes a neat-python DefaultGenome, then a RecurrentNetwork. Its
outputs after 1, 2, 10 and 100 activations on the file's input vector must equal the file's
reference outputs (so the network timed is the network in the file); then `activate` is called on
that input in timed rounds of about --seconds each, the garbage collector off, and the best round's
rate is printed, one line a network:

    neat-python activations/s (N connections): RATE
"""

import argparse
import gc
import json
import os
import sys
import time

import neat

HERE = os.path.dirname(os.path.abspath(__file__))


def network(path, config):
    with open(path) as f:
        spec = json.load(f)
    gcfg = config.genome_config
    genome = neat.DefaultGenome(0)
    for key, node in spec["nodes"].items():
        gene = neat.DefaultGenome.create_node(gcfg, int(key))
        gene.bias, gene.response = node["bias"], node["response"]
        gene.activation, gene.aggregation = "tanh", "sum"
        genome.nodes[int(key)] = gene
    for i, c in enumerate(spec["connections"]):
        genome.add_connection(gcfg, c["in"], c["out"], c["weight"], c["enabled"], innovation=i + 1)
    net = neat.nn.RecurrentNetwork.create(genome, config)
    x = spec["input_vector"]
    for step in range(1, 101):
        out = net.activate(x)
        want = spec["reference"].get(str(step))
        if want is not None and out != want:
            sys.exit(f"{path}: outputs after {step} steps are {out}, the file says {want}")
    net.reset()
    return net, x, sum(c["enabled"] for c in spec["connections"])


def best_rate(net, x, seconds, rounds):
    activate = net.activate
    calls = 1000
    while True:  # calls for one round of about `seconds`
        t0 = time.perf_counter()
        for _ in range(calls):
            activate(x)
        took = time.perf_counter() - t0
        if took >= 0.1:
            break
        calls *= 2
    calls = max(calls, int(calls * seconds / took))
    rates = []
    for _ in range(rounds):
        gc.disable()
        t0 = time.perf_counter()
        for _ in range(calls):
            activate(x)
        rates.append(calls / (time.perf_counter() - t0))
        gc.enable()
    return max(rates)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--seconds", type=float, default=0.5)
    ap.add_argument("--nets", default=os.path.join(HERE, "..", "nets"))
    args = ap.parse_args()
    config = neat.Config(neat.DefaultGenome, neat.DefaultReproduction, neat.DefaultSpeciesSet,
                         neat.DefaultStagnation, os.path.join(HERE, "neat.ini"))
    from importlib.metadata import version
    print(f"# neat-python {version('neat-python')}, Python {sys.version.split()[0]}, "
          f"best of {args.rounds} rounds of about {args.seconds} s")
    for n in (50, 200, 1000):
        net, x, conns = network(os.path.join(args.nets, f"net-{n}.json"), config)
        rate = best_rate(net, x, args.seconds, args.rounds)
        print(f"neat-python activations/s ({conns} connections): {rate:.0f}", flush=True)


if __name__ == "__main__":
    main()
