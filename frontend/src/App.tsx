/** Routes: everything but the log-in page needs a session; /operator needs the operator role. */
import { Navigate, Route, Routes, useLocation } from "react-router-dom";
import { can, homeOf, useSession } from "./auth";
import { Layout } from "./components/Layout";
import { Empty, Loading } from "./components/States";
import { AnalysisPage } from "./pages/AnalysisPage";
import { CampaignPage } from "./pages/CampaignPage";
import { CampaignsPage } from "./pages/CampaignsPage";
import { IterationPage } from "./pages/IterationPage";
import { LoginPage } from "./pages/LoginPage";
import { NewCampaignPage } from "./pages/NewCampaignPage";
import { OperatorPage } from "./operator/OperatorPage";
import { TrialPage } from "./pages/TrialPage";
import { AccountPage } from "./pages/AccountPage";
import { AdminPage } from "./pages/AdminPage";
import { HandoffPage } from "./pages/HandoffPage";
import { RobotsPage } from "./pages/RobotsPage";
import { ComparePage } from "./pages/ComparePage";
import { StudiesPage, StudyPage } from "./pages/StudiesPage";

export function App() {
  const { token, me, loading } = useSession();
  const location = useLocation();
  if (!token) {
    return (
      <Routes>
        <Route path="/login" element={<LoginPage />} />
        <Route path="*" element={<Navigate to="/login" replace state={{ from: location.pathname + location.search }} />} />
      </Routes>
    );
  }
  if (loading || !me) return <Loading what="your session" />;
  return (
    <Layout>
      <Routes>
        <Route path="/" element={<CampaignsPage />} />
        <Route path="/login" element={<Navigate to={homeOf(me.role)} replace />} />
        <Route path="/robots" element={<RobotsPage />} />
        <Route path="/admin" element={<AdminPage />} />
        <Route path="/account" element={<AccountPage />} />
        <Route path="/campaigns/:campaignId/handoff" element={<HandoffPage />} />
        <Route path="/campaigns/new" element={<NewCampaignPage />} />
        <Route path="/campaigns/:campaignId" element={<CampaignPage />} />
        <Route path="/campaigns/:campaignId/analysis" element={<AnalysisPage />} />
        <Route path="/campaigns/:campaignId/runs/:runKey/iterations/:iteration" element={<IterationPage />} />
        <Route path="/trials/:trialId" element={<TrialPage />} />
        <Route path="/compare" element={<ComparePage />} />
        <Route path="/studies" element={<StudiesPage />} />
        <Route path="/studies/:studyId" element={<StudyPage />} />
        <Route
          path="/operator/*"
          element={can.operate(me.role) ? <OperatorPage /> : <Empty title="The operator page needs the operator role." />}
        />
        <Route path="*" element={<Empty title="No such page.">Go back to the campaign list from the menu.</Empty>} />
      </Routes>
    </Layout>
  );
}
