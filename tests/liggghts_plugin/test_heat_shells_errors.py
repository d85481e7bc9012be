"""Bad input to fix heat/shells stops the run with a message that says why."""
import pytest

from cases import parameters as p
from tests.liggghts_plugin import heat_decks as hd

GOOD = "initial_temperature 298.15 gas_conductivity 0.0262"


def deck(fix_args: str = GOOD, group: str = "all", edit=None) -> str:
    text = hd.header() + f"""
create_atoms 1 single 0 0 0.02 units box
set atom 1 diameter 0.02 density {p.POM.density}
group nothing type 3
fix heat {group} heat/shells {fix_args}
run 10
"""
    return edit(text) if edit else text


def replace_line(word, new):
    def edit(text):
        lines = [new if word in line.split() else line for line in text.splitlines()]
        return "\n".join(line for line in lines if line is not None)
    return edit


CASES = {
    "unknown keyword": (deck(GOOD + " shels 10"), "unknown keyword 'shels'"),
    "missing value": (deck(GOOD + " shells"), "keyword 'shells' needs 1 value(s)"),
    "missing second value": (deck(GOOD + " heat_loss 4.04"),
                             "keyword 'heat_loss' needs 2 value(s)"),
    "shells < 1": (deck(GOOD + " shells 0"),
                   "keyword 'shells' must be an integer number of shells in [1, 1000], got '0'"),
    "three cells": (deck(GOOD + " cells 3"),
                    "keyword 'cells' must be 0 (the radial model), 1, 2 or 4..10000 surface "
                    "cells per shell, got '3'"),
    "join_log without a feed": (deck(GOOD + " join_log joins.txt"),
                                "keyword 'join_log' belongs to a fed floor: give "
                                "'feed_temperature', 'feed_stream' or 'discharge_log' too"),
    "heat_loss_share": (deck(GOOD + " heat_loss_share top"),
                        "keyword 'heat_loss_share' must be all (alpha*A over every particle) or "
                        "exposed (over the particles no other particle covers), got 'top'"),
    "cell_every zero": (deck(GOOD + " cells 12 cell_every 0"),
                        "keyword 'cell_every' must be an integer number of thermal updates in "
                        "[1, 1000000] between the conduction steps inside the particles, got '0'"),
    "near_contact beyond 1": (
        deck(GOOD + " near_contact 1.5"),
        "keyword 'near_contact' must be a cutoff gap over the smaller radius in [0, 1] (0: off; "
        "the gas lens of surfaces closer than it), got '1.5'"),
    "near_contact lists lowered": (
        deck(GOOD + " near_contact 0.4", edit=lambda t: t.replace(
            "run 10", "neigh_modify contact_distance_factor 1.2\nrun 10")),
        "near_contact 0.4 needs LIGGGHTS' contact distance factor >= 1.4 so that the "
        "neighbour lists hold every near pair, but it is 1.2 (neigh_modify "
        "contact_distance_factor lowered it: remove that, or set it >= 1.4)"),
    "type_temperature of no type": (
        deck(GOOD + " type_temperature 9 350"),
        "keyword 'type_temperature' must be an atom type in [1, 4] (first value), got '9'"),
    "type_temperature twice": (
        deck(GOOD + " type_temperature 1 350 type_temperature 1 360"),
        "keyword 'type_temperature' must be each atom type once, got '1'"),
    "every < 1": (deck(GOOD + " every 0"),
                  "keyword 'every' must be an integer interval >= 1 time step, got '0'"),
    # the cells' own default interval (parameters.THERMAL_EVERY_CELLS), named
    "record off the cells' default every": (
        deck(GOOD + f" cells 12 record rec {p.THERMAL_EVERY} {10 * p.THERMAL_EVERY}"),
        f"keyword 'record': window steps {p.THERMAL_EVERY} and {10 * p.THERMAL_EVERY} must be "
        f"multiples of 'every' ({p.THERMAL_EVERY_CELLS})"),
    "negative gas conductivity": (
        deck("initial_temperature 298.15 gas_conductivity -0.1"),
        "keyword 'gas_conductivity' must be a conductivity >= 0 W/(m K), got '-0.1'"),
    "negative heat loss": (deck(GOOD + " heat_loss -1 298.15"),
                           "must be a bed-wide alpha*A >= 0 W/K (first value), got '-1'"),
    "bad switch": (deck(GOOD + " conductance both"),
                   "keyword 'conductance' must be one of total (H_c+H_g), solid (H_c), gas (H_g), got 'both'"),
    "no initial temperature": (deck("gas_conductivity 0.0262"),
                               "keyword 'initial_temperature' (K) is required"),
    "negative particle conductivity": (
        deck(edit=replace_line("thermalConductivity",
                               "fix m_lambda all property/global thermalConductivity "
                               "peratomtype -0.292 237 50 50")),
        "thermalConductivity of atom type 1 must be >= 0 W/(m K), got -0.292"),
    "negative capacity": (
        deck(edit=replace_line("thermalCapacity",
                               "fix m_cp all property/global thermalCapacity "
                               "peratomtype 1460 -900 466 466")),
        "thermalCapacity of atom type 2 must be > 0 J/(kg K), got -900"),
    "missing material property": (
        deck(edit=replace_line("thermalCapacity", "# no capacity")),
        "needs the material property 'thermalCapacity'"),
    "group without atoms": (deck(group="nothing"), "group 'nothing' holds no atoms"),
    "not a granular atom style": (
        "atom_style atomic\nunits si\nregion b block 0 1 0 1 0 1\ncreate_box 1 b\n"
        "fix heat all heat/shells " + GOOD + "\n",
        "needs per-atom radius and mass: use atom_style granular"),
}


@pytest.mark.parametrize("name", list(CASES))
def test_bad_input_is_named(deck_runner, name):
    text, message = CASES[name]
    run = deck_runner(text)
    assert run.returncode != 0, run.output
    assert "heat/shells" in run.output
    assert message in run.output, run.output[-2000:]


def test_two_exporters_refused(deck_runner):
    text = deck(edit=lambda t: t.replace(
        "run 10", f"fix heat2 all heat/shells {GOOD}\nrun 10"))
    run = deck_runner(text)
    assert run.returncode != 0
    assert "exports Temp as well; give 'export_temp no'" in run.output


def test_second_instance_without_export_runs(deck_runner):
    text = deck(edit=lambda t: t.replace(
        "run 10", f"fix heat2 all heat/shells {GOOD} export_temp no shells 3\nrun 10"))
    run = deck_runner(text)
    assert run.returncode == 0, run.output[-2000:]


@pytest.mark.parametrize("model", ["", " cells 12 every 100", " every 100 cells 12"])
def test_radial_default_and_a_given_every_take_a_window_of_hundreds(deck_runner, model):
    """The window the cells' default refuses above: the radial model's
    default interval (parameters.THERMAL_EVERY) and an explicit one take it."""
    assert p.THERMAL_EVERY == 100 and p.THERMAL_EVERY % p.THERMAL_EVERY_CELLS   # refused above
    run = deck_runner(deck(GOOD + model + f" record rec {p.THERMAL_EVERY} {10 * p.THERMAL_EVERY}"))
    assert run.returncode == 0, run.output[-2000:]
