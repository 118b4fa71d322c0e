/** The frame of every page: the navigation bar with the user's name (their account page), role
 * and log-out. */
import type { ReactNode } from "react";
import { NavLink } from "react-router-dom";
import { can, useSession } from "../auth";

export function Layout({ children }: { children: ReactNode }) {
  const { me, logOut } = useSession();
  return (
    <div className="app">
      <header className="topbar">
        <NavLink to="/" className="brand">
          <span className="brand-mark" aria-hidden>◉</span> StrideLab
        </NavLink>
        <nav>
          <NavLink to="/" end>Campaigns</NavLink>
          {can.steer(me?.role) && <NavLink to="/campaigns/new">New campaign</NavLink>}
          <NavLink to="/compare">Compare</NavLink>
          <NavLink to="/studies">Studies</NavLink>
          {can.operate(me?.role) && <NavLink to="/operator">Operator</NavLink>}
          {can.operate(me?.role) && <NavLink to="/robots">Robots</NavLink>}
          {can.administer(me?.role) && <NavLink to="/admin">Users</NavLink>}
        </nav>
        <div className="user">
          <NavLink to="/account" className="user-name" title="Your account: change your password">{me?.username}</NavLink>
          <span className="badge">{me?.role}</span>
          <button type="button" className="link" onClick={() => void logOut()}>Log out</button>
        </div>
      </header>
      <main>{children}</main>
    </div>
  );
}
