//! What a scenario's layout search runs on: one station, or a population whose first patient's
//! station the problem is stated on (`rehab-layout optimise`, the Python package's `optimise`).

use super::Scenario;
use crate::layout::population::Population;
use crate::layout::LayoutProblem;
use crate::station::Station;
use crate::Result;

/// The stations of a scenario's layout: its own station, or its population's.
#[derive(Debug)]
pub enum LayoutSetup {
    /// One patient.
    Station(Box<Station>),
    /// A `[population]`: the problem is stated on the first patient's station.
    Population(Population),
}

impl LayoutSetup {
    /// The station the problem is stated on: the scenario's, or the population's first
    /// patient's.
    pub fn station(&self) -> &Station {
        match self {
            LayoutSetup::Station(s) => s,
            LayoutSetup::Population(p) => &p.members[0].station,
        }
    }

    /// The population, when the scenario has one.
    pub fn population(&self) -> Option<&Population> {
        match self {
            LayoutSetup::Station(_) => None,
            LayoutSetup::Population(p) => Some(p),
        }
    }
}

impl Scenario {
    /// The stations this scenario's layout runs on ([`Scenario::population`] when it has a
    /// `[population]`, else [`Scenario::station`]).
    ///
    /// # Examples
    /// ```
    /// use optimiser::layout::{self, Scenario};
    /// let scenario = Scenario::thesis();
    /// let setup = scenario.layout_setup().unwrap();
    /// assert!(setup.population().is_none());
    /// let problem = scenario.layout_problem(&setup);
    /// assert_eq!(layout::optimise(&problem).unwrap().len(), 2);
    /// ```
    pub fn layout_setup(&self) -> Result<LayoutSetup> {
        Ok(match self.population()? {
            Some(p) => LayoutSetup::Population(p),
            None => LayoutSetup::Station(Box::new(self.station()?)),
        })
    }

    /// The layout problem of this scenario on `setup`: [`Scenario::problem`] on its station,
    /// with its population.
    pub fn layout_problem<'a>(&self, setup: &'a LayoutSetup) -> LayoutProblem<'a> {
        let mut problem = self.problem(setup.station());
        problem.population = setup.population();
        problem
    }
}
