"""CPPN genomes as MultiNEAT builds, mutates and evaluates them (ci-group/MultiNEAT at
7f40de3: src/NeuralNetwork.cpp, src/Genome.cpp), on small hand-built genomes."""

from __future__ import annotations

import math
import statistics

import pytest

from evomorph.errors import InputError
from evomorph.genome.cppn import ACTIVATIONS
from evomorph.genome.operators import CppnOperators, CppnSpace, neat_random, random_state_for


def only(operator: str) -> dict[str, float]:
    """Roulette weights that pick ``operator`` every time."""
    ops = dict(add_node=0.0, add_connection=0.0, activation=0.0, weights=0.0)
    ops[operator] = 1.0
    return ops


def space(n_in=2, n_out=2, bugs=(), **ops) -> CppnSpace:
    return CppnSpace(
        name="t", num_inputs=n_in, num_outputs=n_out, ops=CppnOperators(**ops), reference_bugs=bugs
    )


def node(key, activation="tanh", a=1.0, split_y=1.0):
    return {
        "key": key, "activation": activation, "aggregation": "sum", "bias": 0.0,
        "response": a, "time_constant": 1.0, "split_y": split_y,
    }  # fmt: skip


def genome(sp: CppnSpace, nodes, links):
    """A genome from nodes and (in, out, weight) links; inputs are keys −1, −2, …"""
    data = {
        "nodes": nodes,
        "connections": [
            {"in": i, "out": o, "innovation": n, "weight": w, "enabled": True}
            for n, (i, o, w) in enumerate(links)
        ],
    }
    return sp.from_dict(data, key=0)


def test_activation_functions_take_the_slope_a():
    f = ACTIVATIONS
    assert f["tanh"](0.5, 2.0) == math.tanh(1.0)
    assert f["sin"](0.5, 3.0) == math.sin(1.5)
    assert f["gauss"](0.5, 2.0) == (math.exp(-0.5) - 0.5) * 2.0
    assert f["gauss"](0.0, 6.0) == 1.0
    assert f["signed_step"](0.0, 5.0) == -1.0 and f["signed_step"](1e-12, 5.0) == 1.0
    assert f["identity"](2.5, 6.0) == 2.5


def _two_layer(sp):
    # out0 = tanh(3.025·(1.5·h − 0.25)), h = sin(2·0.5·x); out1 has no link: gauss(0) = 1
    return genome(
        sp,
        [node(0, "tanh", 3.025), node(1, "gauss", 4.0), node(2, "sin", 2.0, 0.5)],
        [(-2, 2, 0.5), (2, 0, 1.5), (-1, 0, -0.25)],
    )


def test_feed_forward_query_computes_every_node_from_this_query():
    sp = space()
    cppn = sp.compile(_two_layer(sp))
    for x in (1.0, -1.0, 1.0):
        out = cppn([1.0, x])
        assert out[0] == math.tanh((math.sin(0.5 * x * 2.0) * 1.5 + 1.0 * -0.25) * 3.025)
        assert out[1] == 1.0


def test_one_activation_step_sees_the_previous_querys_hidden_values():
    sp = space(bugs=["one_activation_step"])
    g = _two_layer(sp)
    cppn = sp.compile(g)
    h = lambda x: math.sin(0.5 * x * 2.0)  # noqa: E731
    out = lambda h_prev: math.tanh((h_prev * 1.5 + 1.0 * -0.25) * 3.025)  # noqa: E731
    assert cppn([1.0, 1.0]) == [out(0.0), 1.0]  # h starts at 0 (flushed network)
    assert cppn([1.0, -1.0]) == [out(h(1.0)), 1.0]
    assert cppn([1.0, 5.0]) == [out(h(-1.0)), 1.0]
    assert sp.compile(g)([1.0, 5.0]) == [out(0.0), 1.0]  # a new compile starts flushed


def test_a_loop_is_refused_by_the_feed_forward_cppn_and_runs_one_step_at_a_time():
    nodes = [node(0), node(1), node(2, "identity", split_y=0.5), node(3, "identity", split_y=0.5)]
    links = [(-2, 2, 1.0), (2, 3, 1.0), (3, 2, 0.5), (3, 0, 1.0)]
    with pytest.raises(ValueError, match="loop"):
        space().compile(genome(space(), nodes, links))
    sp = space(bugs=["one_activation_step"])
    cppn = sp.compile(genome(sp, nodes, links))
    # h2' = x + 0.5·h3, h3' = h2, out0' = tanh(h3)
    assert cppn([1.0, 2.0])[0] == 0.0  # h2 = 2, h3 = 0
    assert cppn([1.0, 2.0])[0] == 0.0  # h2 = 2, h3 = 2
    assert cppn([1.0, 2.0])[0] == math.tanh(2.0)  # h2 = 3, h3 = 2


def test_a_new_genome_is_multineats_fully_connected_zero_weight_start():
    sp = space(n_in=5, n_out=5)
    with neat_random(random_state_for(1, "t")):
        g = sp.new_genome(0, 0)
    assert list(g.connections) == [(i, o) for o in range(5) for i in (-1, -2, -3, -4, -5)]
    assert all(cg.weight == 0.0 and cg.enabled for cg in g.connections.values())
    for o in range(5):
        ng = g.nodes[o]
        assert (ng.activation, ng.response, ng.split_y, ng.bias) == ("tanh", 3.025, 1.0, 0.0)
    assert sp.compile(g)([1.0, 2, -3, 4, 5]) == [0.0] * 5  # every output ties


def test_add_node_splits_a_link_and_removes_it():
    sp = space(**only("add_node"))
    g = genome(sp, [node(0), node(1)], [(-2, 0, 0.7), (-1, 1, 0.3)])
    with neat_random(random_state_for(3, "t")):
        for _ in range(20):
            trial = sp.copy(g, 1)
            assert sp.mutate(trial) == "add_node"
            # the link from the constant input (the bias, input 0) is never split
            assert (-1, 1) in trial.connections and (-2, 0) not in trial.connections
            new = max(trial.nodes)
            assert list(trial.connections)[-2:] == [(-2, new), (new, 0)]
            assert trial.connections[(-2, new)].weight == 1.0
            assert trial.connections[(new, 0)].weight == 0.7
            hidden = trial.nodes[new]
            assert hidden.split_y == 0.5 and 0.05 <= hidden.response <= 6.0
    # only bias links: nothing to split
    only_bias = genome(sp, [node(0), node(1)], [(-1, 0, 0.7), (-1, 1, 0.3)])
    with neat_random(random_state_for(3, "t")):
        assert sp.mutate(only_bias) == "none"
    # the reference's MultiNEAT takes the last input for the bias
    last = space(bugs=["bias_is_last_input"], **only("add_node"))
    g = genome(last, [node(0), node(1)], [(-2, 0, 0.7), (-1, 1, 0.3)])
    with neat_random(random_state_for(3, "t")):
        assert last.mutate(g) == "add_node"
    assert (-2, 0) in g.connections and (-1, 1) not in g.connections


def test_new_hidden_nodes_draw_their_slope_uniformly():
    sp = space(**only("add_node"))
    slopes, kinds = [], set()
    with neat_random(random_state_for(4, "t")):
        for _ in range(2000):
            g = genome(sp, [node(0), node(1)], [(-2, 0, 0.7)])
            sp.mutate(g)
            slopes.append(g.nodes[max(g.nodes)].response)
            kinds.add(g.nodes[max(g.nodes)].activation)
    assert min(slopes) >= 0.05 and max(slopes) <= 6.0
    assert statistics.fmean(slopes) == pytest.approx(3.025, abs=0.1)
    assert statistics.pstdev(slopes) == pytest.approx(5.95 / math.sqrt(12), abs=0.1)
    assert kinds == set(ACTIVATIONS)


def _added_links(sp, g, seeds=300):
    added = set()
    for seed in range(seeds):
        trial = sp.copy(g, 1)
        with neat_random(random_state_for(seed, "links")):
            if sp.mutate(trial) == "add_connection":
                (new,) = set(trial.connections) - set(g.connections)
                added.add(new)
    return added


def test_add_link_runs_from_lower_to_higher_split_y_and_never_closes_a_loop():
    ops = only("add_connection")
    nodes = [node(0), node(1), node(2, split_y=0.5), node(3, split_y=0.5), node(4, split_y=0.75)]
    links = [(-1, 0, 1.0), (-2, 2, 1.0), (2, 3, 1.0), (3, 1, 1.0), (-2, 4, 1.0), (4, 0, 1.0)]
    free = {
        (i, o)
        for i in (-1, -2, 2, 3, 4)
        for o in (0, 1, 2, 3, 4)
        if i != o and (i, o) not in {(a, b) for a, b, _ in links}
    }
    split_y = {-1: 0.0, -2: 0.0, 0: 1.0, 1: 1.0, 2: 0.5, 3: 0.5, 4: 0.75}
    forward = {(i, o) for i, o in free if split_y[i] <= split_y[o]}
    # 4 → 2 and 4 → 3 run backwards (no loop, but SplitY falls); 3 → 2 closes 2 → 3 → 2
    assert (4, 2) in free - forward and (4, 3) in free - forward and (3, 2) in forward
    sp = space(**ops)
    assert _added_links(sp, genome(sp, nodes, links)) == forward - {(3, 2)}
    loops = space(bugs=["one_activation_step"], **ops)
    assert _added_links(loops, genome(loops, nodes, links)) == forward
    # the new link's weight is U(−1, 1)
    with neat_random(random_state_for(1, "w")):
        weights = []
        for _ in range(500):
            g = genome(sp, nodes, links)
            sp.mutate(g)
            weights.append(list(g.connections.values())[-1].weight)
    assert max(map(abs, weights)) <= 1.0 and statistics.pstdev(weights) > 0.5


def test_add_link_fails_on_the_full_initial_genome_and_the_roulette_redraws():
    sp = space(n_in=5, n_out=5)
    with neat_random(random_state_for(2, "t")):
        g = sp.new_genome(0, 0)
        names = {sp.mutate(sp.copy(g, 1)) for _ in range(300)}
    # no link can be added (every input → output exists, outputs start none)
    assert "add_connection" not in names and "weights" in names


def _weights_only(**ops):
    return space(n_in=2, n_out=1, add_node=0.0, add_connection=0.0, activation=0.0, **ops)


def test_weight_mutation_perturbs_uniformly_and_replaces_the_links_added_last():
    sp = _weights_only(severe_weights=0.0, weight_replace_rate=0.0)
    # 2 initial links + 3 added: the tail starts at max(int(0.8·5), 2) = 4
    nodes = [node(0), node(1, split_y=0.5), node(2, split_y=0.5)]
    links = [(-1, 0, 5.0), (-2, 0, 7.95), (-2, 1, 5.0), (1, 0, 5.0), (-1, 2, 5.0)]
    steps = []
    with neat_random(random_state_for(5, "t")):
        for _ in range(3000):
            g = genome(sp, nodes, links)
            assert sp.mutate(g) == "weights"
            w = [cg.weight for cg in g.connections.values()]
            assert all(4.8 <= x <= 5.2 for x in (w[0], w[2], w[3]))
            assert 7.75 <= w[1] <= 8.0  # clamped to MaxWeight
            assert -1.0 <= w[4] <= 1.0  # the tail link is always replaced
            steps.append(w[0] - 5.0)
    assert statistics.pstdev(steps) == pytest.approx(0.2 / math.sqrt(3), abs=0.006)
    # with as many links as at the start, nothing is on the tail
    small = genome(sp, [node(0)], [(-1, 0, 5.0), (-2, 0, 5.0)])
    with neat_random(random_state_for(5, "t")):
        sp.mutate(small)
    assert all(4.8 <= cg.weight <= 5.2 for cg in small.connections.values())


def test_weight_replacement_rate_and_the_severe_branch():
    sp = _weights_only(severe_weights=0.0)
    replaced = 0
    with neat_random(random_state_for(6, "t")):
        for _ in range(2000):
            g = genome(sp, [node(0)], [(-1, 0, 5.0), (-2, 0, 5.0)])
            sp.mutate(g)
            replaced += sum(abs(cg.weight) <= 1.0 for cg in g.connections.values())
    assert replaced / 4000 == pytest.approx(0.2, abs=0.03)
    severe = _weights_only(severe_weights=1.0)
    lost = _weights_only(severe_weights=1.0, bugs=["discarded_severe_weights"])
    with neat_random(random_state_for(7, "t")):
        g = genome(severe, [node(0)], [(-1, 0, 5.0), (-2, 0, 5.0)])
        h = genome(lost, [node(0)], [(-1, 0, 5.0), (-2, 0, 5.0)])
        assert severe.mutate(g) == "weights" and lost.mutate(h) == "weights"
    assert all(abs(cg.weight) <= 1.0 for cg in g.connections.values())  # all replaced
    assert all(cg.weight == 5.0 for cg in h.connections.values())  # drawn, never stored


def test_activation_mutation_reaches_outputs_and_fails_on_the_same_function():
    ops = dict(add_node=0.0, add_connection=0.0, activation=1.0, weights=0.0)
    sp = space(**ops)
    changed = set()
    with neat_random(random_state_for(8, "t")):
        for _ in range(200):
            g = genome(sp, [node(0), node(1)], [(-1, 0, 1.0)])
            assert sp.mutate(g) == "activation"
            after = [g.nodes[0].activation, g.nodes[1].activation]
            assert after.count("tanh") == 1  # exactly one output changed
            changed.update(after)
    assert changed == set(ACTIVATIONS)
    fixed = space(mutate_output_activation=False, max_attempts=50, **ops)
    with neat_random(random_state_for(8, "t")):
        assert fixed.mutate(genome(fixed, [node(0), node(1)], [(-1, 0, 1.0)])) == "none"


def test_genome_json_round_trips_slopes_and_depths():
    sp = space(n_in=3, n_out=2, add_node=0.3)
    with neat_random(random_state_for(9, "t")):
        g = sp.new_genome(0, 50)
    data = CppnSpace.to_dict(g)
    assert any(n["response"] != 3.025 for n in data["nodes"])
    assert {n["split_y"] for n in data["nodes"]} > {1.0}
    assert CppnSpace.to_dict(sp.from_dict(data, key=0)) == data
    del data["nodes"][0]["split_y"]
    with pytest.raises(InputError, match="malformed"):
        sp.from_dict(data, key=0)


def test_unknown_reference_bugs_are_refused():
    with pytest.raises(InputError, match="unknown CPPN reference bug"):
        space(bugs=["copy_parent_1"])
