/** The operator's place (issue 5): the scoring form for real-robot trials mounts here. */
import { Empty } from "../components/States";

export function OperatorPage() {
  return (
    <section className="page">
      <h1>Operator</h1>
      <Empty title="No real-robot trials to score here yet.">
        The scoring form for real-robot campaigns lives on this page. Start a campaign with a real robot, and its
        trials wait here for you, one at a time.
      </Empty>
    </section>
  );
}
