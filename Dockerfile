# One image for the StrideLab server and its simulation workers (docker-compose.yml runs both).
FROM python:3.11-slim
ENV PYTHONUNBUFFERED=1 PIP_NO_CACHE_DIR=1 MUJOCO_GL=egl
WORKDIR /app
COPY requirements.lock pyproject.toml README.md alembic.ini ./
RUN pip install -r requirements.lock
COPY backend backend
COPY sim_worker sim_worker
COPY migrations migrations
COPY examples examples
RUN pip install --no-deps -e .
# The server (the dashboard, when built into backend/static, is served at /)
EXPOSE 8000
CMD ["stridelab", "serve", "--host", "0.0.0.0", "--port", "8000"]
