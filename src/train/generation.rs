//! What a search (the GA, CMA-ES) shows after each generation and returns at its end: one pair
//! of types for both, generic over the member searched (a GA string, a point of the unit cube)
//! and over what the evaluator returns for each.

/// One generation, as the search's observer sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct Generation<'a, M, T> {
    /// 1-based generation number (1 = the initial population).
    pub number: usize,
    /// The members evaluated in this generation.
    pub members: &'a [M],
    pub fitness: &'a [f64],
    /// What the evaluator returned for each member.
    pub evaluations: &'a [T],
    /// Index of the generation's best member.
    pub best: usize,
    /// The best member so far and its fitness.
    pub best_ever: (&'a M, f64),
    /// Members evaluated so far, this generation's included.
    pub evaluated: usize,
}

/// The end of a search.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchResult<M, T> {
    /// The best member evaluated.
    pub best: M,
    pub best_fitness: f64,
    /// The evaluator's output for the best member.
    pub best_evaluation: T,
    /// Generation in which the best member was first evaluated (1-based).
    pub best_generation: usize,
    /// Generations run (fewer than the budget if stopped).
    pub generations_run: usize,
    /// Members evaluated.
    pub evaluated: usize,
}
